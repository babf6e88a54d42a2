#pragma once
// Validated YAML configuration. A component declares a Schema (every key
// with its type, range and default); load_config() reads the file, applies
// --set key=value overrides, and refuses an unknown key, a wrong type or an
// out-of-range value with an Error (code 2) naming the file, the key and what
// was expected. Nothing here is real-time safe: read the config before the
// loop starts.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "engram/runtime/result.hpp"

namespace engram {

enum class ValueType { Int, Double, Bool, String, IntList };

struct ConfigField {
  std::string key;  // dotted path, e.g. "loop.period_ms"
  ValueType type = ValueType::String;
  std::string default_value;
  double min = 0, max = 0;  // numeric range (inclusive) when has_range
  bool has_range = false;
  std::vector<std::string> choices;  // allowed strings when non-empty
  std::string help;
  std::string reference_default;  // shown by reference() when the default depends on the machine
};

class ConfigSchema {
 public:
  ConfigSchema& add_int(std::string key, std::int64_t def, std::int64_t min, std::int64_t max, std::string help);
  ConfigSchema& add_double(std::string key, double def, double min, double max, std::string help);
  ConfigSchema& add_bool(std::string key, bool def, std::string help);
  ConfigSchema& add_string(std::string key, std::string def, std::string help, std::vector<std::string> choices = {});
  ConfigSchema& add_int_list(std::string key, std::string def_csv, std::int64_t min, std::int64_t max, std::string help);
  const ConfigField* find(const std::string& key) const;
  /// `text` stands for `key`'s default in reference() (a default that
  /// depends on the machine, e.g. its host name). The key must exist.
  ConfigSchema& reference_default(const std::string& key, std::string text);
  const std::vector<ConfigField>& fields() const { return fields_; }
  /// Text for --help: one line per key with type, default and range, then
  /// the keys of the kinds not chosen, by kind.
  std::string describe() const;

  /// Keys that apply only when the string key `selector` names `kind`: its
  /// value is KIND or KIND:ARG (camera.source=sim:WORLD, actuator.driver=ros2).
  /// load_config offers them only then, and names the kind when a file or
  /// --set gives one of them while another kind is chosen. `add` declares
  /// the keys on the schema it is given.
  ConfigSchema& add_keys_for(std::string selector, std::string kind, std::function<void(ConfigSchema&)> add);
  /// Every key as the rows of a Markdown table (key, type, default,
  /// applies with, meaning): the --help-keys output that docs/config.md is
  /// made from. Paths under `strip` are written relative to it.
  std::string reference(const std::string& strip = {}) const;
  /// Every key, whichever kind is chosen (for --help-keys and references).
  ConfigSchema every_key() const;
  /// The keys that apply with `values` (key -> value of each selector;
  /// a selector absent from it takes its default).
  ConfigSchema chosen(const std::map<std::string, std::string>& values) const;
  bool has_kinds() const { return !kinds_.empty(); }
  /// Why a key is not offered ("applies with camera.source=sim; ..."), or
  /// empty when it is no key of a kind left out.
  std::string left_out(const std::string& key) const;

 private:
  struct KindKeys {
    std::string selector, kind;
    std::function<void(ConfigSchema&)> add;
  };
  ConfigSchema& add(ConfigField f);
  std::vector<ConfigField> fields_;
  std::vector<KindKeys> kinds_;
  std::map<std::string, std::string> left_out_;  // key -> "selector=kind", in a chosen() schema
  std::map<std::string, std::string> chosen_values_;  // selector -> value, in a chosen() schema
};

class Config {
 public:
  std::int64_t get_int(const std::string& key) const;
  double get_double(const std::string& key) const;
  bool get_bool(const std::string& key) const;
  const std::string& get_string(const std::string& key) const;
  std::vector<std::int64_t> get_int_list(const std::string& key) const;
  const std::string& source() const { return source_; }
  /// The effective configuration as YAML-ish "key: value" lines.
  std::string dump() const;

 private:
  friend Result<Config> load_config(const ConfigSchema&, const std::string&, const std::vector<std::string>&);
  friend Result<Config> load_config_text(const ConfigSchema&, const std::string&, const std::string&,
                                         const std::vector<std::string>&);
  const std::string& raw(const std::string& key) const;
  std::map<std::string, std::string> values_;  // validated, normalised text
  std::string source_;
};

/// Reads `file` (may be empty: defaults only) then applies `sets`
/// ("key=value"). Errors have code 2.
Result<Config> load_config(const ConfigSchema& schema, const std::string& file, const std::vector<std::string>& sets);
/// The schema with the keys of the kinds `cfg` chooses (see add_keys_for).
ConfigSchema resolve_kinds(const ConfigSchema& schema, const Config& cfg);
/// Same from YAML text; `name` is used in messages.
Result<Config> load_config_text(const ConfigSchema& schema, const std::string& yaml, const std::string& name,
                                const std::vector<std::string>& sets);

}  // namespace engram
