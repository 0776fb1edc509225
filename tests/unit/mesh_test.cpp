// Placeholder: issue 13 part "mesh" fills this file.
