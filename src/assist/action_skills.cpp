// PlanAction text form.
#include "mobimo/assist/action_skills.hpp"

#include <cctype>
#include <stdexcept>

namespace mobimo::assist {

std::string PlanAction::text() const {
  std::string s = "(" + name;
  for (const std::string& a : args) s += " " + a;
  return s + ")";
}

PlanAction parsePlanAction(std::string_view text) {
  std::size_t b = 0;
  std::size_t e = text.size();
  while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
  if (e - b < 3 || text[b] != '(' || text[e - 1] != ')') {
    throw std::invalid_argument("expected one action such as (grasp omnirob c1 shelf), got '" +
                                std::string(text) + "'");
  }
  PlanAction a;
  std::string word;
  const auto flush = [&] {
    if (word.empty()) return;
    if (a.name.empty())
      a.name = word;
    else
      a.args.push_back(word);
    word.clear();
  };
  for (std::size_t i = b + 1; i + 1 < e; ++i) {
    const char c = text[i];
    if (c == '(' || c == ')') {
      throw std::invalid_argument("nested parentheses in action '" + std::string(text) + "'");
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      flush();
    } else {
      word.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    }
  }
  flush();
  if (a.name.empty()) throw std::invalid_argument("empty action '" + std::string(text) + "'");
  return a;
}

}  // namespace mobimo::assist
