#pragma once
// Option parsing and output helpers shared by command files (apps/mobimo/cli_options.cpp).
// Every failure is an InputError (exit code 2, one stderr line naming the option or file).
#include "cli.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mobimo::cli {

/// "a,b,c,...": finite numbers, any count; throws InputError naming the option.
std::vector<double> parseNumberList(const std::string& text, const char* what);
/// Exactly `count` comma-separated numbers ("0.6,0.2,0.9"); `what` names the option.
std::vector<double> parseNumberList(const std::string& text, std::size_t count, const char* what);

/// One number, or nullopt for an empty text.
std::optional<double> parseOptionalNumber(const std::string& text, const char* what);

/// "a,b,c" without empty items and without the word "none".
std::vector<std::string> splitNameList(const std::string& text);

/// A progress bar on stderr (fraction in [0, 1]) when stderr is a terminal; empty otherwise.
std::function<void(double)> terminalProgressBar();

/// Throws unless the folder `path` would be written into exists (checked before long work).
void checkWritable(const std::string& path);

/// Writes `text` to `path` and says so on stderr ("<what> <path>"); `what` names it in errors.
void writeTextFile(const std::string& path, const std::string& text, const char* what);

/// Adds --json to `cmd` and a callback that runs `compute()` (a library call returning a typed
/// result) and prints the result as toJson(result) (found by argument-dependent lookup in the
/// result's namespace) with --json, or through `text(result)` without.
template <typename Compute, typename Text>
void addJsonRun(CLI::App* cmd, Context& context, Compute compute, Text text) {
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "print one JSON object");
  cmd->callback([json, compute, text, &context] {
    const auto result = compute();
    if (*json)
      printJson(toJson(result));
    else
      text(result);
    context.exit_code = 0;
  });
}

}  // namespace mobimo::cli
