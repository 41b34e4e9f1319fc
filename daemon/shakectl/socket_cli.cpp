#include "daemon/shakectl/socket_cli.hpp"

#include <filesystem>

#include "daemon/protocol/utf8.hpp"

namespace shake::daemon::shakectl {
namespace {

using nlohmann::json;
using protocol::FieldType;

std::string option_name(const protocol::FieldSpec& f) {
  std::string name = f.cli != nullptr ? f.cli : f.name;
  for (char& c : name) {
    if (c == '_') c = '-';
  }
  return "--" + name;
}

std::string absolute(const std::string& path) {
  return std::filesystem::absolute(path).lexically_normal().string();
}

CLI::Validator range_check(const protocol::Range& r) {
  return CLI::Validator(
      [r](std::string& input) -> std::string {
        try {
          if (r.holds(std::stod(input))) return {};
        } catch (const std::exception&) {
        }
        return "must be in " + r.describe() + ", got " + input;
      },
      "in " + r.describe());
}

/// The request is a UTF-8 line: an argument that is not UTF-8 is a usage error here, not a
/// request the JSON writer cannot write.
const CLI::Validator& utf8_check() {
  static const CLI::Validator v(
      [](std::string& input) -> std::string {
        return protocol::is_valid_utf8(input) ? std::string() : "is not valid UTF-8";
      },
      "UTF-8");
  return v;
}

/// A path names a file: an empty one is a usage error (std::filesystem::absolute throws on
/// it, and shakectl died in std::terminate; found by fuzz_shakectl_args).
const CLI::Validator& path_check() {
  static const CLI::Validator v(
      [](std::string& input) -> std::string {
        return input.empty() ? "is empty: give a file's path" : std::string();
      },
      "PATH");
  return v;
}

CLI::Option* add_field(CLI::App& sub, const protocol::FieldSpec& f, FieldInput& in) {
  const bool positional = f.positional >= 0;
  const std::string name =
      positional ? std::string(f.metavar ? f.metavar : f.name) : option_name(f);
  CLI::Option* o = nullptr;
  switch (f.type) {
    case FieldType::Boolean:
      if (f.cli_sets != nullptr) {
        o = sub.add_option(name, in.text, f.help);  // `--resume DIR`: a flag with a value
      } else {
        o = sub.add_flag(name, in.flag, f.help);
      }
      break;
    case FieldType::Number:
      o = sub.add_option(name, in.number, f.help);
      break;
    case FieldType::Integer:
      o = sub.add_option(name, in.integer, f.help);
      break;
    case FieldType::StringList:
      o = sub.add_option(name, in.list, f.help);
      break;
    case FieldType::String:
    case FieldType::Path:
      o = sub.add_option(name, in.text, f.help);
      break;
  }
  if (f.type == FieldType::String || f.type == FieldType::Path || f.type == FieldType::StringList ||
      f.cli_sets != nullptr) {
    o->check(utf8_check());
  }
  if (f.type == FieldType::Path || f.cli_sets != nullptr) o->check(path_check());
  if (f.metavar != nullptr && f.type != FieldType::Boolean) o->type_name(f.metavar);
  if (f.metavar != nullptr && f.cli_sets != nullptr) o->type_name(f.metavar);
  if (!f.choices.empty()) {
    std::vector<std::string> values;
    for (const auto& c : f.choices) values.emplace_back(c.value);
    o->check(CLI::IsMember(values));
  }
  if (f.range) o->check(range_check(*f.range));
  return o;
}

bool is_set_elsewhere(const protocol::CommandSpec& spec, const char* field) {
  for (const auto& f : spec.fields) {
    if (f.cli_sets != nullptr && std::string(f.cli_sets) == field) return true;
  }
  return false;
}

}  // namespace

std::vector<SocketSubcommand> add_socket_commands(CLI::App& app) {
  const auto table = protocol::command_table();
  std::vector<SocketSubcommand> subs(table.size());
  for (std::size_t i = 0; i < table.size(); ++i) {
    const auto& spec = table[i];
    SocketSubcommand& s = subs[i];
    s.spec = &spec;
    s.app = app.add_subcommand(spec.name, spec.help);
    s.app->footer(std::string("reply: ") + spec.reply);
    for (const auto& f : spec.fields) {
      FieldInput& in = s.inputs[f.name];
      in.option = add_field(*s.app, f, in);
      if (f.required && !is_set_elsewhere(spec, f.name)) in.option->required();
    }
    // CLI11 has no "required unless": these run after parsing, as the daemon checks them too.
    std::vector<std::pair<CLI::Option*, CLI::Option*>> one_of;  // (field, or this one)
    for (const auto& f : spec.fields) {
      CLI::Option* o = s.inputs.at(f.name).option;
      for (const char* other : f.excludes) o->excludes(s.inputs.at(other).option);
      if (f.required_unless != nullptr)
        one_of.emplace_back(o, s.inputs.at(f.required_unless).option);
      if (f.cli_sets != nullptr) {
        // `--resume DIR` gives `out` as well: one of the two is needed, not both.
        CLI::Option* target = s.inputs.at(f.cli_sets).option;
        o->excludes(target);
        one_of.emplace_back(target, o);
      }
    }
    if (!one_of.empty()) {
      s.app->callback([one_of] {
        for (const auto& [field, alternative] : one_of) {
          if (field->count() == 0 && alternative->count() == 0) {
            throw CLI::RequiredError(field->get_name() + " (or " + alternative->get_name() + ")");
          }
        }
      });
    }
  }
  return subs;
}

json build_request(const SocketSubcommand& sub) {
  json r = {{"cmd", sub.spec->name}};
  for (const auto& f : sub.spec->fields) {
    const FieldInput& in = sub.inputs.at(f.name);
    if (in.option->count() == 0) continue;
    switch (f.type) {
      case FieldType::Boolean:
        if (f.cli_sets != nullptr) {
          r[f.name] = true;
          r[f.cli_sets] = absolute(in.text);
        } else if (in.flag) {
          r[f.name] = true;
        }
        break;
      case FieldType::Number:
        r[f.name] = in.number;
        break;
      case FieldType::Integer:
        r[f.name] = in.integer;
        break;
      case FieldType::StringList:
        r[f.name] = in.list;
        break;
      case FieldType::String:
        r[f.name] = in.text;
        break;
      case FieldType::Path:
        r[f.name] = absolute(in.text);
        break;
    }
  }
  return r;
}

}  // namespace shake::daemon::shakectl
