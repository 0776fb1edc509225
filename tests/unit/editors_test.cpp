// Placeholder: issue 13 part "editors" fills this file.
