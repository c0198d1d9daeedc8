#include <sstream>
#include <string>

#include "occamview/experiment/report.h"
#include "report_data.h"

namespace occamview {

// ---------------------------------------------------------------------------------------------
// Tables

namespace {

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string latexEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '%' || c == '&' || c == '_' || c == '#' || c == '$') o += '\\';
    o += c;
  }
  // ± and Δ for LaTeX
  std::string r;
  for (std::size_t i = 0; i < o.size(); ++i) {
    if (o.compare(i, 2, "±") == 0) {
      r += "$\\pm$";
      i += 1;
    } else if (o.compare(i, 2, "Δ") == 0) {
      r += "$\\Delta$";
      i += 1;
    } else
      r += o[i];
  }
  return r;
}

}  // namespace

namespace report_detail {

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else
      o += c;
  }
  return o;
}

}  // namespace report_detail

using report_detail::htmlEscape;

std::string Table::markdown() const {
  std::ostringstream o;
  o << "**" << title << "**\n\n|";
  for (const auto& h : header) o << " " << h << " |";
  o << "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) o << (i == 0 ? "---|" : "---:|");
  o << "\n";
  for (const auto& r : rows) {
    o << "|";
    for (const auto& c : r) o << " " << c << " |";
    o << "\n";
  }
  return o.str();
}

std::string Table::csv() const {
  std::ostringstream o;
  for (std::size_t i = 0; i < header.size(); ++i) o << (i ? "," : "") << csvField(header[i]);
  o << "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) o << (i ? "," : "") << csvField(r[i]);
    o << "\n";
  }
  return o.str();
}

std::string Table::latex() const {
  std::ostringstream o;
  o << "% " << title << "\n\\begin{tabular}{l" << std::string(header.size() - 1, 'r') << "}\n\\toprule\n";
  for (std::size_t i = 0; i < header.size(); ++i) o << (i ? " & " : "") << latexEscape(header[i]);
  o << " \\\\\n\\midrule\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) o << (i ? " & " : "") << latexEscape(r[i]);
    o << " \\\\\n";
  }
  o << "\\bottomrule\n\\end{tabular}\n";
  return o.str();
}

std::string Table::html() const {
  std::ostringstream o;
  o << "<h3 id=\"" << id << "\">" << htmlEscape(title) << "</h3>\n<p><a href=\"tables/" << id
    << ".md\">md</a> · <a href=\"tables/" << id << ".csv\">csv</a> · <a href=\"tables/" << id
    << ".tex\">tex</a></p>\n<table>\n<tr>";
  for (const auto& h : header) o << "<th>" << htmlEscape(h) << "</th>";
  o << "</tr>\n";
  for (const auto& r : rows) {
    o << "<tr>";
    for (const auto& c : r) o << "<td>" << htmlEscape(c) << "</td>";
    o << "</tr>\n";
  }
  o << "</table>\n";
  return o.str();
}

}  // namespace occamview
