// Escaping of text for HTML and XML output (element text and double-quoted
// attribute values): the one escape of the project, used by the flight and
// campaign reports (HTML) and the SROS2 policies (XML).
#pragma once

#include <string>

namespace ironflight::config {

// `s` with <, >, & and " replaced by their character entity references.
inline std::string escapeMarkup(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace ironflight::config
