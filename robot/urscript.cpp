#include "robot/urscript.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace robot::urscript {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool validName(const std::string& n) {
  if (n.empty() || !(std::isalpha(static_cast<unsigned char>(n[0])) || n[0] == '_')) return false;
  for (char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

std::string num(double v) {
  if (!std::isfinite(v)) throw std::invalid_argument("URScript: a non-finite number");
  char b[32];
  std::snprintf(b, sizeof b, "%.6f", v);
  return b;
}

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// A strict number: the whole text must be one finite double.
double number(const std::string& t, const std::string& where) {
  const std::string s = trim(t);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    throw ScriptError(where + ": '" + s + "' is not a number");
  return v;
}

}  // namespace

Pose toolDown(double x, double y, double z, double theta) {
  return {x, y, z, kPi * std::cos(theta / 2), kPi * std::sin(theta / 2), 0.0};
}

double toolYaw(const Pose& p) { return 2.0 * std::atan2(p[4], p[3]); }

std::string write(const Program& p) {
  if (!validName(p.name)) throw std::invalid_argument("URScript: bad program name '" + p.name + "'");
  std::string s = "def " + p.name + "():\n";
  for (const Statement& st : p.body) {
    switch (st.kind) {
      case Statement::Kind::MoveL: {
        const Move& m = st.move;
        if (!(m.a > 0) || !(m.v > 0)) throw std::invalid_argument("URScript movel: a and v must be positive");
        s += " movel(p[";
        for (int i = 0; i < 6; ++i) s += (i ? "," : "") + num(m.target[i]);
        s += "], a=" + num(m.a) + ", v=" + num(m.v) + ")\n";
        break;
      }
      case Statement::Kind::Sleep:
        if (!(st.seconds >= 0)) throw std::invalid_argument("URScript sleep: negative time");
        s += " sleep(" + num(st.seconds) + ")\n";
        break;
      case Statement::Kind::Text:
        for (char c : st.text)
          if (c == '"' || c == '\n' || c == '\\') throw std::invalid_argument("URScript textmsg: quote, backslash or newline in the text");
        s += " textmsg(\"" + st.text + "\")\n";
        break;
    }
  }
  return s + "end\n";
}

Program parse(const std::string& text) {
  Program p;
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size()) {
    const size_t nl = text.find('\n', start);
    std::string l = text.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back(l);
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
  size_t i = 0;
  while (i < lines.size() && trim(lines[i]).empty()) ++i;
  auto where = [&](size_t k) { return "line " + std::to_string(k + 1); };
  if (i == lines.size()) throw ScriptError("an empty program");
  const std::string& head = lines[i];
  if (head.rfind("def ", 0) != 0 || head.size() < 8 || head.substr(head.size() - 3) != "():")
    throw ScriptError(where(i) + ": expected 'def name():' in column 1, got '" + head + "'");
  p.name = trim(head.substr(4, head.size() - 7));
  if (!validName(p.name)) throw ScriptError(where(i) + ": bad program name '" + p.name + "'");
  bool ended = false;
  for (++i; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    if (trim(l).empty()) continue;
    if (ended) throw ScriptError(where(i) + ": text after 'end'");
    if (l == "end") {
      ended = true;
      continue;
    }
    if (!std::isspace(static_cast<unsigned char>(l[0])))
      throw ScriptError(where(i) + ": a body line must be indented: '" + l + "'");
    const std::string t = trim(l);
    Statement st;
    if (t.rfind("movel(p[", 0) == 0 && t.back() == ')') {
      const size_t close = t.find(']');
      if (close == std::string::npos) throw ScriptError(where(i) + ": movel: no ']'");
      const std::string list = t.substr(8, close - 8);
      size_t k = 0, s0 = 0;
      for (; k < 6; ++k) {
        const size_t comma = list.find(',', s0);
        if ((comma == std::string::npos) != (k == 5)) throw ScriptError(where(i) + ": movel: a pose has 6 numbers");
        st.move.target[k] = number(list.substr(s0, comma == std::string::npos ? std::string::npos : comma - s0), where(i));
        s0 = comma + 1;
      }
      const std::string rest = t.substr(close + 1, t.size() - close - 2);  // ", a=..., v=..."
      size_t pos = 0;
      bool first = true;
      while (pos <= rest.size()) {
        const size_t comma = rest.find(',', pos);
        const std::string arg = trim(rest.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
        pos = comma == std::string::npos ? rest.size() + 1 : comma + 1;
        if (first) {  // what stands between ']' and the first comma
          first = false;
          if (!arg.empty()) throw ScriptError(where(i) + ": movel: '" + arg + "' after the pose");
          continue;
        }
        if (arg.rfind("a=", 0) == 0) st.move.a = number(arg.substr(2), where(i));
        else if (arg.rfind("v=", 0) == 0) st.move.v = number(arg.substr(2), where(i));
        else throw ScriptError(where(i) + ": movel: unknown argument '" + arg + "'");
      }
      if (!(st.move.a > 0) || !(st.move.v > 0)) throw ScriptError(where(i) + ": movel: a and v must be positive");
    } else if (t.rfind("sleep(", 0) == 0 && t.back() == ')') {
      st.kind = Statement::Kind::Sleep;
      st.seconds = number(t.substr(6, t.size() - 7), where(i));
      if (st.seconds < 0) throw ScriptError(where(i) + ": sleep: negative time");
    } else if (t.rfind("textmsg(\"", 0) == 0 && t.size() >= 11 && t.substr(t.size() - 2) == "\")") {
      st.kind = Statement::Kind::Text;
      st.text = t.substr(9, t.size() - 11);
    } else {
      throw ScriptError(where(i) + ": not understood: '" + t + "'");
    }
    p.body.push_back(st);
  }
  if (!ended) throw ScriptError("no 'end' in column 1 closes 'def " + p.name + "():'");
  return p;
}

}  // namespace robot::urscript
