// doa-train train --recipe FILE: a recipe file's keys as the flags they stand for
// (nn/train/train_options.h: RecipeFlags, ExpandRecipes).
#include <fmt/format.h>
#include <toml++/toml.h>

#include <fstream>
#include <sstream>

#include "nn/train/train_options.h"

namespace doa::train {

Result<std::vector<std::string>> RecipeFlags(const std::string& toml_text,
                                             const std::string& source) {
  toml::table table;
  try {
    table = toml::parse(toml_text, source);
  } catch (const toml::parse_error& err) {
    return Error{fmt::format("{}:{}: {}", source, err.source().begin.line, err.description())};
  }
  // Which keys are switches: the train command's flags that take no value.
  CLI::App app;
  const TrainFlags flags(app);
  const auto is_switch = [&app](const std::string& flag) {
    const CLI::Option* option = app.get_option_no_throw(flag);
    return option != nullptr && option->get_expected_max() == 0;
  };
  std::vector<std::string> out;
  for (const auto& [key, node] : table) {
    const std::string name(key.str());
    const std::string flag = "--" + name;
    if (flag == "--recipe" || flag == "--run-dir" || flag == "--resume") {
      return Error{
          fmt::format("{}: {} belongs on the command line, not in a recipe", source, name)};
    }
    if (const auto b = node.value_exact<bool>()) {
      if (!is_switch(flag)) {
        return Error{fmt::format("{}: {} takes a value, not true/false", source, name)};
      }
      if (*b) out.push_back(flag);
      continue;
    }
    if (is_switch(flag)) {
      return Error{fmt::format("{}: {} is a switch: write true or false", source, name)};
    }
    std::string value;
    if (const toml::array* list = node.as_array()) {
      for (const toml::node& item : *list) {
        const auto text = item.value_exact<std::string>();
        if (!text) return Error{fmt::format("{}: {} must list strings", source, name)};
        value += (value.empty() ? "" : ",") + *text;
      }
    } else if (const auto text = node.value_exact<std::string>()) {
      value = *text;
    } else if (const auto i = node.value_exact<std::int64_t>()) {
      value = std::to_string(*i);
    } else if (const auto d = node.value_exact<double>()) {
      value = fmt::format("{}", *d);
    } else {
      return Error{fmt::format("{}: {} has a value of an unsupported type", source, name)};
    }
    out.push_back(flag);
    out.push_back(value);
  }
  return out;
}

Result<std::vector<std::string>> ExpandRecipes(const std::vector<std::string>& args) {
  std::vector<std::string> recipes;
  std::vector<std::string> rest;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string path;
    if (args[i] == "--recipe") {
      if (i + 1 >= args.size()) return Error{"--recipe needs a value"};
      path = args[++i];
    } else if (args[i].starts_with("--recipe=")) {
      path = args[i].substr(std::string_view("--recipe=").size());
    } else {
      rest.push_back(args[i]);
      continue;
    }
    std::ifstream in(path);
    if (!in) return Error{fmt::format("--recipe: {}: cannot open", path)};
    std::stringstream text;
    text << in.rdbuf();
    Result<std::vector<std::string>> flags = RecipeFlags(text.str(), path);
    if (!flags) return flags.error();
    recipes.insert(recipes.end(), flags->begin(), flags->end());
  }
  recipes.insert(recipes.end(), rest.begin(), rest.end());
  return recipes;
}

}  // namespace doa::train
