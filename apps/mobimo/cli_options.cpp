// Option parsing and output helpers shared by command files (cli_options.hpp).
#include "cli_options.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli.hpp"

namespace mobimo::cli {

std::vector<double> parseNumberList(const std::string& text, const char* what) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError(std::string(what) + ": '" + item + "' is not a number");
    }
    if (!std::isfinite(v.back()))
      throw InputError(std::string(what) + ": '" + item + "' is not finite");
  }
  return v;
}

std::vector<double> parseNumberList(const std::string& text, std::size_t count, const char* what) {
  std::vector<double> v = parseNumberList(text, what);
  if (v.size() != count)
    throw InputError(std::string(what) + ": expected " + std::to_string(count) +
                     " comma-separated numbers, got '" + text + "'");
  return v;
}

std::optional<double> parseOptionalNumber(const std::string& text, const char* what) {
  if (text.empty()) return std::nullopt;
  return parseNumberList(text, 1, what)[0];
}

std::vector<std::string> splitNameList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty() && item != "none") out.push_back(item);
  return out;
}

std::function<void(double)> terminalProgressBar() {
  if (!isatty(STDERR_FILENO)) return {};
  return [](double f) {
    const int width = 40, done = static_cast<int>(f * width);
    std::cerr << "\r[" << std::string(static_cast<size_t>(done), '#')
              << std::string(static_cast<size_t>(width - done), ' ') << "] "
              << static_cast<int>(100 * f) << "%" << (f >= 1.0 ? "\n" : "") << std::flush;
  };
}

void checkWritable(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::absolute(path).parent_path();
  if (!std::filesystem::is_directory(parent))
    throw InputError(path + ": the folder " + parent.string() + " does not exist");
}

void writeTextFile(const std::string& path, const std::string& text, const char* what) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write the " + what);
  out << text;
  if (!out) throw InputError(path + ": cannot write the " + what);
  std::cerr << what << " " << path << "\n";
}

}  // namespace mobimo::cli
