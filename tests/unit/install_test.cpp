// Placeholder: issue 13 part "install" fills this file.
