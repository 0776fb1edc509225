// Text from outside the program, escaped for the place it is written to.
//
// File names, scene text, param names and flag values are data. Wherever
// such text leaves sdfc it goes through the one function for its sink, which
// takes any bytes (NUL, control characters, invalid UTF-8 included) and gives
// text that the sink can only read as text: never a command (gnuplot), code
// (GLSL), markup (HTML, Markdown), a new record (CSV) or a terminal control
// sequence. Valid UTF-8 outside the control ranges is kept where the sink can
// hold it, so names in other scripts still read as written.
#pragma once
#include <string>
#include <string_view>

namespace sdf {

// For a terminal or a log: printable UTF-8 as it is; a C0 control character,
// DEL, a C1 control (U+0080-U+009F) and the bidirectional overrides and
// isolates (U+202A-U+202E, U+2066-U+2069, which reorder what a terminal
// shows) as an escape: \n \r \t \e, else \xNN for a byte and \u{NNNN} for a
// code point; a byte that is not UTF-8 as \xNN. The result is one line.
std::string terminal_text(std::string_view s);

// For the inside of a GLSL `//` comment: printable ASCII as it is, any other
// byte as \xNN, and '\' as \\ (a backslash before a line end would join the
// next line to the comment). The result is one line of printable ASCII.
std::string glsl_comment_text(std::string_view s);

// A JSON string literal, quotes included: '"' and '\' escaped, control
// characters and DEL as \uXXXX (\n \t \r as such), a byte that is not UTF-8
// as \ufffd; '<', '>', '&', U+2028 and U+2029 as \u escapes too, so the
// literal is also safe inside an HTML <script> element ("</script>",
// "<!--") and inside JavaScript source.
std::string json_string(std::string_view s);

// For HTML text and attribute values: & < > " ' as character references; a
// control character other than tab and newline, a bidirectional control and
// a byte that is not UTF-8 as U+FFFD (so in the sinks below too).
std::string html_text(std::string_view s);

// A gnuplot string for a command (set title, plot 'FILE'): single-quoted,
// where gnuplot substitutes no backquoted command and no @macro; a quote
// becomes U+2019 (gnuplot 5.4 misreads runs of doubled quotes); a control
// character, a bidirectional control or a byte that is not UTF-8 becomes '?'
// (a line break would end the command).
std::string gnuplot_string(std::string_view s);

// A gnuplot string inside an inline data block ($data << EOD): double-quoted
// (data are never substituted, and the data reader knows no single quotes);
// '"' becomes '\'', a control character, a bidirectional control or a byte
// that is not UTF-8 '?', so no text can end the field, the line or the block.
std::string gnuplot_datum(std::string_view s);

// One CSV field (RFC 4180): quoted when it holds a comma, a quote, a line
// break or leading or trailing space, with quotes doubled; a field that a
// spreadsheet would read as a formula (first character = + - @, tab or CR)
// gets a leading '\''. Control characters other than tab and line breaks,
// and bytes that are not UTF-8, become U+FFFD.
std::string csv_field(std::string_view s);

// For Markdown text (a heading, a table cell): every ASCII punctuation
// character that Markdown or inline HTML could read backslash-escaped, a
// control character (line breaks included) or a byte that is not UTF-8 as
// U+FFFD.
std::string markdown_text(std::string_view s);

// A Markdown code span of s: fenced with one more backtick than the longest
// run of backticks in s (and padded with a space where s starts or ends with
// one), control characters and bytes that are not UTF-8 as U+FFFD.
std::string markdown_code(std::string_view s);

}  // namespace sdf
