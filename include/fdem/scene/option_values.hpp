// The values of a scene's options beyond its core description (water, earthquake, loads, bolts:
// each an option type of the scene-file reader, fdem/io/scene_option.hpp), kept by the option's
// name, so that a new option adds its own value type without a field in fdem::scene.
#pragma once

#include <any>
#include <map>
#include <string>
#include <utility>

namespace fdem {

/// One value per option name; copied with the scene (a probability realisation may change it).
class option_values {
public:
  /// The value of option `name` as `T`, or nullptr when the scene has none.
  template <class T> const T* find(const std::string& name) const {
    const auto it = values_.find(name);
    return it == values_.end() ? nullptr : std::any_cast<T>(&it->second);
  }
  template <class T> T* find(const std::string& name) {
    const auto it = values_.find(name);
    return it == values_.end() ? nullptr : std::any_cast<T>(&it->second);
  }
  /// Sets (or replaces) option `name`'s value.
  template <class T> T& set(const std::string& name, T value) {
    return std::any_cast<T&>(values_[name] = std::move(value));
  }
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  void erase(const std::string& name) { values_.erase(name); }
  bool empty() const { return values_.empty(); }

private:
  std::map<std::string, std::any> values_;
};

} // namespace fdem
