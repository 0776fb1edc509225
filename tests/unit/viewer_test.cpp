// Placeholder: issue 13 part "viewer" fills this file.
