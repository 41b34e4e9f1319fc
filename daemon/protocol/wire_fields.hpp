// The one field list of each reply and event type, from which its JSON and its reference come.
//
// A reply body or an event is a plain struct with a static fields(): each member once, with
// its name on the wire, whether it is always there, and what it means. to_json and from_json
// (nlohmann's ADL functions, below) walk that list, and so does the generated reference in
// docs/protocol.md (wire_reference.hpp): the daemon writes, shakectl reads and the docs show
// the same names, and a name changed in the list changes all three (a test pins the names).
//
//   struct SetReply {
//     std::string path;
//     double value = 0;
//     static constexpr const char* kTypeName = "SetReply";
//     static constexpr auto fields() {
//       using enum Presence;
//       return std::tuple{field("path", &SetReply::path, Required, "the setting"),
//                         field("value", &SetReply::value, Required, "its new value")};
//     }
//   };
//
// A reader refuses a line without a Required field, or with a field of the wrong JSON type,
// with a WireError naming the field ("missing field 'loop.wakeup_us'"); fields it does not
// know are ignored (a newer daemon may add some).
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace shake::protocol {

using json = nlohmann::json;

/// Whether a field is on the wire, and what a reader does without it.
enum class Presence : std::uint8_t {
  Required,  ///< in every line; a reader refuses a line without it
  Always,    ///< in every line the daemon writes; a reader without it keeps the member's default
  Optional,  ///< only when it applies (a std::optional member, absent otherwise)
  Nullable,  ///< in every line, null when there is none (a std::optional member; a reader
             ///< takes a missing one as null)
};
/// "required", "always", "optional", "nullable": the docs' words.
const char* presence_name(Presence p);

template <class Owner, class Member>
struct Field {
  const char* name;
  Member Owner::*member;
  Presence presence;
  const char* doc;
};

template <class Owner, class Member>
constexpr Field<Owner, Member> field(const char* name, Member Owner::*member, Presence presence,
                                     const char* doc) {
  return {name, member, presence, doc};
}

/// A type with a field list: a reply body, an event, or an object inside one.
template <class T>
concept Described = requires {
  { T::kTypeName } -> std::convertible_to<const char*>;
  T::fields();
};

/// An event: a described type with the name its lines carry in "event".
template <class T>
concept Event = Described<T> && requires {
  { T::kEvent } -> std::convertible_to<const char*>;
};

/// A line that does not fit its type: which field (a dotted path) and what is wrong.
class WireError : public std::exception {
 public:
  static WireError missing(std::string field);
  static WireError wrong(std::string problem);
  [[nodiscard]] const char* what() const noexcept override { return what_.c_str(); }
  [[nodiscard]] const std::string& path() const { return path_; }
  /// The error seen from the object around it: `outer` is the field (or "[i]") it is in.
  void nest_in(std::string_view outer);

 private:
  WireError(std::string path, std::string problem, bool is_missing);
  void compose();
  std::string path_;
  std::string problem_;
  bool missing_ = false;
  std::string what_;
};

namespace wire_detail {

template <class T>
inline constexpr bool is_optional_v = false;
template <class T>
inline constexpr bool is_optional_v<std::optional<T>> = true;
template <class T>
inline constexpr bool is_vector_v = false;
template <class T>
inline constexpr bool is_vector_v<std::vector<T>> = true;
template <class T>
inline constexpr bool is_array_v = false;
template <class T, std::size_t N>
inline constexpr bool is_array_v<std::array<T, N>> = true;

/// An Optional or Nullable member is a std::optional; no other is.
template <class Owner, class M>
constexpr bool presence_fits(const Field<Owner, M>& f) {
  return is_optional_v<M> == (f.presence == Presence::Optional || f.presence == Presence::Nullable);
}

/// Every member's presence fits its type, and no name comes twice.
template <Described T>
consteval bool fields_are_consistent() {
  return std::apply(
      [](const auto&... f) {
        const std::array<std::string_view, sizeof...(f)> names{f.name...};
        for (std::size_t i = 0; i < names.size(); ++i) {
          for (std::size_t k = i + 1; k < names.size(); ++k) {
            if (names[i] == names[k]) return false;
          }
        }
        return (presence_fits(f) && ...);
      },
      T::fields());
}

template <class M>
json encode(const M& v);

template <class T, class Owner, class M>
void encode_field(json& j, const T& v, const Field<Owner, M>& f) {
  const M& m = v.*(f.member);
  if constexpr (is_optional_v<M>) {
    if (m) {
      j[f.name] = encode(*m);
    } else if (f.presence == Presence::Nullable) {
      j[f.name] = nullptr;
    }
  } else {
    j[f.name] = encode(m);
  }
}

template <class M>
json encode(const M& v) {
  if constexpr (Described<M>) {
    static_assert(fields_are_consistent<M>(),
                  "a std::optional member is Optional or Nullable, no other is, no name twice");
    json j = json::object();
    std::apply([&](const auto&... f) { (encode_field(j, v, f), ...); }, M::fields());
    return j;
  } else if constexpr (is_optional_v<M>) {
    return v ? encode(*v) : json(nullptr);
  } else if constexpr (is_vector_v<M> || is_array_v<M>) {
    json a = json::array();
    for (const auto& e : v) a.push_back(encode(e));
    return a;
  } else {
    return json(v);  // a string, a number, a boolean, or JSON as it is
  }
}

[[noreturn]] void wrong_type(const char* expected, const json& got);

template <class M>
void decode_into(const json& j, M& out);

template <class T, class Owner, class M>
void decode_field(const json& j, T& out, const Field<Owner, M>& f) {
  M& m = out.*(f.member);
  const auto it = j.find(f.name);
  if (it == j.end()) {
    if (f.presence == Presence::Required) throw WireError::missing(f.name);
    if constexpr (is_optional_v<M>) m.reset();
    return;  // Always: the member keeps its default
  }
  try {
    decode_into(*it, m);
  } catch (WireError& e) {
    e.nest_in(f.name);
    throw;
  }
}

template <class M>
void decode_into(const json& j, M& out) {
  if constexpr (Described<M>) {
    static_assert(fields_are_consistent<M>(),
                  "a std::optional member is Optional or Nullable, no other is, no name twice");
    if (!j.is_object()) wrong_type("an object", j);
    std::apply([&](const auto&... f) { (decode_field(j, out, f), ...); }, M::fields());
  } else if constexpr (is_optional_v<M>) {
    if (j.is_null()) {
      out.reset();
      return;
    }
    typename M::value_type v{};
    decode_into(j, v);
    out = std::move(v);
  } else if constexpr (is_vector_v<M> || is_array_v<M>) {
    if (!j.is_array()) wrong_type("a list", j);
    if constexpr (is_vector_v<M>) {
      out.assign(j.size(), typename M::value_type{});
    } else if (j.size() != out.size()) {
      throw WireError::wrong("expected a list of " + std::to_string(out.size()) + ", got " +
                             std::to_string(j.size()));
    }
    for (std::size_t i = 0; i < j.size(); ++i) {
      try {
        decode_into(j[i], out[i]);
      } catch (WireError& e) {
        e.nest_in("[" + std::to_string(i) + "]");
        throw;
      }
    }
  } else if constexpr (std::is_same_v<M, json>) {
    out = j;
  } else if constexpr (std::is_same_v<M, std::string>) {
    if (!j.is_string()) wrong_type("a string", j);
    out = j.get<std::string>();
  } else if constexpr (std::is_same_v<M, bool>) {
    if (!j.is_boolean()) wrong_type("true or false", j);
    out = j.get<bool>();
  } else if constexpr (std::is_integral_v<M>) {
    if (!j.is_number_integer()) wrong_type("an integer", j);
    // Checked before it is narrowed, as requests are.
    const bool fits = j.is_number_unsigned() ? std::in_range<M>(j.get<std::uint64_t>())
                                             : std::in_range<M>(j.get<std::int64_t>());
    if (!fits) throw WireError::wrong("out of range: " + j.dump());
    out = j.is_number_unsigned() ? static_cast<M>(j.get<std::uint64_t>())
                                 : static_cast<M>(j.get<std::int64_t>());
  } else if constexpr (std::is_floating_point_v<M>) {
    if (!j.is_number()) wrong_type("a number", j);
    out = j.get<M>();
  } else {
    static_assert(std::is_void_v<M>, "a member type without a wire form");
  }
}

}  // namespace wire_detail

// nlohmann's ADL hooks: `json j = reply;` and `j.get<StatusReply>()`.
template <Described T>
void to_json(json& j, const T& v) {
  j = wire_detail::encode(v);
}
template <Described T>
void from_json(const json& j, T& v) {
  wire_detail::decode_into(j, v);
}

/// T as JSON: what `json j = v;` does, for a described type of any namespace.
template <Described T>
json encode(const T& v) {
  return wire_detail::encode(v);
}

/// A line's object as T, or a WireError naming the field that does not fit.
template <Described T>
T decode(const json& j) {
  T v{};
  wire_detail::decode_into(j, v);
  return v;
}

/// Whether T's field list has `name` (for lines written by hand, checked at compile time).
template <Described T>
consteval bool has_field(std::string_view name) {
  return std::apply([&](const auto&... f) { return ((name == f.name) || ...); }, T::fields());
}

}  // namespace shake::protocol
