#include "daemon/protocol/wire_reference.hpp"

#include <array>
#include <set>
#include <string_view>
#include <utility>

#include "daemon/protocol/event_types.hpp"
#include "daemon/protocol/reply_envelope.hpp"
#include "daemon/protocol/reply_types.hpp"

namespace shake::protocol {
namespace {

using wire_detail::is_array_v;
using wire_detail::is_optional_v;
using wire_detail::is_vector_v;

template <class F>
struct MemberOf;
template <class Owner, class M>
struct MemberOf<Field<Owner, M>> {
  using type = M;
};
template <class F>
using member_of = typename MemberOf<std::remove_cvref_t<F>>::type;

/// How the docs name a member's JSON type.
template <class M>
std::string wire_type_name() {
  if constexpr (Described<M>) {
    return std::string("`") + M::kTypeName + "`";
  } else if constexpr (is_optional_v<M>) {
    return wire_type_name<typename M::value_type>() + " or null";
  } else if constexpr (is_vector_v<M>) {
    return "[" + wire_type_name<typename M::value_type>() + "]";
  } else if constexpr (is_array_v<M>) {
    std::string items;
    for (std::size_t i = 0; i < std::tuple_size_v<M>; ++i) {
      items += (i == 0 ? "" : ", ") + wire_type_name<typename M::value_type>();
    }
    return "[" + items + "]";
  } else if constexpr (std::is_same_v<M, json>) {
    return "JSON";
  } else if constexpr (std::is_same_v<M, std::string>) {
    return "string";
  } else if constexpr (std::is_same_v<M, bool>) {
    return "boolean";
  } else if constexpr (std::is_integral_v<M>) {
    return "integer";
  } else {
    static_assert(std::is_floating_point_v<M>);
    return "number";
  }
}

/// A field's type: its presence says whether it may be absent or null.
template <class M>
std::string field_type_name() {
  if constexpr (is_optional_v<M>) {
    return wire_type_name<typename M::value_type>();
  } else {
    return wire_type_name<M>();
  }
}

std::string table_cell(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

class Reference {
 public:
  /// T's table under `heading`, then the objects inside it not shown yet.
  template <Described T>
  void write(const std::string& heading) {
    written_.insert(T::kTypeName);
    out_ += heading + "\n\n| field | type | presence | meaning |\n| --- | --- | --- | --- |\n";
    std::apply(
        [&](const auto&... f) {
          ((out_ += "| `" + std::string(f.name) + "` | " +
                    table_cell(field_type_name<member_of<decltype(f)>>()) + " | " +
                    presence_name(f.presence) + " | " + table_cell(f.doc) + " |\n"),
           ...);
        },
        T::fields());
    out_ += "\n";
    std::apply([&](const auto&... f) { (inner<member_of<decltype(f)>>(T::kTypeName), ...); },
               T::fields());
  }
  [[nodiscard]] bool written(const char* type_name) const { return written_.contains(type_name); }
  void text(const std::string& s) { out_ += s; }
  std::string take() { return std::move(out_); }

 private:
  /// An object inside `parent`, once; events have their own table.
  template <class M>
  void inner(const char* parent) {
    if constexpr (is_optional_v<M> || is_vector_v<M> || is_array_v<M>) {
      inner<typename M::value_type>(parent);
    } else if constexpr (Described<M> && !Event<M>) {
      if (written(M::kTypeName)) return;
      write<M>(std::string("#### `") + M::kTypeName + "` (in `" + parent + "`)");
    }
  }

  std::string out_;
  std::set<std::string, std::less<>> written_;
};

/// Each command's reply, commands with the same reply under one heading, in the table's order.
template <std::size_t... I>
void write_replies(Reference& r, std::index_sequence<I...>) {
  const std::array<const char*, sizeof...(I)> types{
      std::tuple_element_t<I, ReplyTypes>::kTypeName...};
  const auto write_one = [&]<std::size_t K>() {
    using T = std::tuple_element_t<K, ReplyTypes>;
    if (r.written(T::kTypeName)) return;
    std::string commands;
    for (std::size_t k = 0; k < types.size(); ++k) {
      if (std::string_view(types[k]) != T::kTypeName) continue;
      commands += (commands.empty() ? "`" : ", `") +
                  std::string(spec_of(static_cast<Command>(k)).name) + "`";
    }
    r.write<T>("#### " + commands + ": `" + T::kTypeName + "`");
  };
  (write_one.template operator()<I>(), ...);
}

template <class... E>
void write_events(Reference& r, std::type_identity<std::tuple<E...>>) {
  (r.write<E>(std::string("#### `") + E::kEvent + "`: `" + E::kTypeName + "`"), ...);
}

}  // namespace

std::string markdown_wire_reference() {
  Reference r;
  r.text("### Every reply\n\n");
  r.write<ReplyEnvelope>("#### `ReplyEnvelope`");
  r.text("### Replies\n\n");
  write_replies(r, std::make_index_sequence<std::tuple_size_v<ReplyTypes>>());
  r.text("### Events\n\nEach line also has `event`, the name in its heading.\n\n");
  write_events(r, std::type_identity<EventTypes>());
  std::string out = r.take();
  out.pop_back();  // one newline at the end, as the table before the end marker
  return out;
}

}  // namespace shake::protocol
