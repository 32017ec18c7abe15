#pragma once
/// \file
/// A diagram drawn as Graphviz DOT text (`dot -Tpng`): a box per block with its states
/// and what it declares (linear, sampled, events), an arrow per connection labelled with
/// its ports and size, the exported ports as plain labels. Generated from the diagram
/// itself, so a figure of it cannot drift from the code (scripts/figures.sh).

#include <sstream>
#include <string>

#include "tfc/sim/diagram.hpp"

namespace tfc::sim {

namespace detail {
/// A DOT string literal: quotes and backslashes escaped, control characters dropped.
inline std::string dot_quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}
}  // namespace detail

inline std::string to_dot(const Diagram& d, const std::string& title) {
  std::ostringstream out;
  out << "digraph " << detail::dot_quoted(title) << " {\n  rankdir=LR;\n  label=" << detail::dot_quoted(title)
      << ";\n  node [shape=box, style=rounded, fontname=Helvetica];\n  edge [fontname=Helvetica, fontsize=10];\n";
  for (std::size_t i = 0; i < d.block_count(); ++i) {
    const Block& b = d.block(i);
    std::string what = std::to_string(b.state_size()) + " states";
    if (b.discrete_size() > 0)
      what += ", " + std::to_string(b.discrete_size()) + " discrete" +
              (b.period() > 0 ? " every " + std::to_string(b.period()).substr(0, 6) + " s" : "");
    if (b.root_count() > 0) what += ", " + std::to_string(b.root_count()) + " root functions";
    what += b.linear() ? "\\nlinear" : "\\nnonlinear";
    out << "  " << detail::dot_quoted(d.block_name(i)) << " [label=\"" << d.block_name(i) << "\\n" << what << "\"];\n";
  }
  const auto block_of = [](const std::string& ref) { return ref.substr(0, ref.find('.')); };
  const auto port_of = [](const std::string& ref) {
    const auto dot = ref.find('.');
    return dot == std::string::npos ? ref : ref.substr(dot + 1);
  };
  for (const auto& c : d.connections()) {
    const bool from_outside = c.from.find('.') == std::string::npos, to_outside = c.to.find('.') == std::string::npos;
    const std::string from = from_outside ? "in:" + c.from : block_of(c.from), to = to_outside ? "out:" + c.to : block_of(c.to);
    if (from_outside) out << "  " << detail::dot_quoted(from) << " [shape=plaintext, label=" << detail::dot_quoted(c.from) << "];\n";
    if (to_outside) out << "  " << detail::dot_quoted(to) << " [shape=plaintext, label=" << detail::dot_quoted(c.to) << "];\n";
    out << "  " << detail::dot_quoted(from) << " -> " << detail::dot_quoted(to) << " [label="
        << detail::dot_quoted(port_of(c.from) + " -> " + port_of(c.to) + " (" + std::to_string(c.size) + ")") << "];\n";
  }
  out << "}\n";
  return out.str();
}

}  // namespace tfc::sim
