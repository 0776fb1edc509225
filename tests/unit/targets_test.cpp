// Placeholder: issue 13 part "targets" fills this file.
