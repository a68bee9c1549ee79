#pragma once
/// @file
/// The one JSON text writer of every output file (summary.json, view.json,
/// the failure summary of an output folder, the arm bench summary) and the
/// one way JSON is embedded into the viewer's HTML page, so a name from a
/// mission file or `--set` (quotes, backslashes, newlines, control
/// characters, `</script>`) can never break a file or a page
/// (core/json_check.hpp reads JSON back). Set-up and write time only, never
/// inside a cycle.

#include <cstddef>
#include <string>
#include <string_view>

namespace locoman {

/// Appends `s` as a JSON string literal: `"` and `\` escaped, \n \r \t \b \f
/// short, every other control character (U+0000..U+001F, U+007F) as \u00XX,
/// U+2028 / U+2029 as \u2028 / \u2029 (line breaks to JavaScript), valid
/// UTF-8 passed through, and each byte of an invalid UTF-8 sequence as
/// \ufffd (so the file is always valid UTF-8).
void appendJsonString(std::string& out, std::string_view s);
/// `s` as a JSON string literal (appendJsonString).
std::string jsonString(const std::string& s);
/// A JSON number with printf `format` (default: 9 significant digits); null when not finite.
std::string jsonNumber(double v, const char* format = "%.9g");

/// JSON text made safe to inline in an HTML <script> element: every `<`,
/// `>` and `&` becomes \u003c, \u003e, \u0026. In valid JSON these occur
/// only inside strings, where the escapes mean the same characters, so the
/// text parses to the same value while `</script>`, `<!--` or `<script>`
/// from the data can never end the element or change how the HTML parser
/// reads it. Check the text first (json_check.hpp): this is not for other text.
std::string jsonForHtmlScript(std::string_view json);

}  // namespace locoman
