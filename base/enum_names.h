// Names of enumerators and the way back, from one table per enum.
//
// An enum that users name in flags, model files and summaries (ModeFamily,
// SegmentationSource, Dof, ...) has one table of {value, name} pairs. Its Name function
// is NameOf(table, value) and its Parse function ParseName(table, name, &value): the two
// directions read the same table, so they cannot disagree, and a new enumerator is one
// line. Lookups are linear scans (tables have 2-8 entries).
//
//   NameOf(table, v)         = table[i].name for the first i with table[i].value == v,
//                              `unknown` when no entry has v
//   ParseName(table, s, &v)  = true and v = table[i].value for the first i with
//                              table[i].name == s (exact, case-sensitive); false and v
//                              untouched otherwise
//   NameList(table)          = "a, b or c" (the names in table order, for error messages)
//
//   enum class Color { kRed, kBlue };
//   constexpr slds::EnumName<Color> kColorNames[] = {{Color::kRed, "red"},
//                                                    {Color::kBlue, "blue"}};
//   const char* name = slds::NameOf(kColorNames, Color::kBlue);          // "blue"
//   Color color = Color::kBlue;
//   bool known = slds::ParseName(kColorNames, "red", &color);            // true, kRed
//   std::string expected = slds::NameList(kColorNames);                  // "red or blue"
//
// (A Name and a Parse function then read: return slds::NameOf(kColorNames, c);
// return slds::ParseName(kColorNames, s, c);)
#ifndef SLDS_BASE_ENUM_NAMES_H_
#define SLDS_BASE_ENUM_NAMES_H_

#include <cstddef>
#include <string>

namespace slds {

// One entry of an enum's name table. Enum may also be int, for integer constants that
// act as an enum (the detector's cue and feature indices).
template <typename Enum>
struct EnumName {
  Enum value;
  const char* name;
};

template <typename Enum, std::size_t N>
const char* NameOf(const EnumName<Enum> (&table)[N], Enum value,
                   const char* unknown = "unknown") {
  for (const EnumName<Enum>& entry : table) {
    if (entry.value == value) return entry.name;
  }
  return unknown;
}

template <typename Enum, std::size_t N>
bool ParseName(const EnumName<Enum> (&table)[N], const std::string& name, Enum* value) {
  for (const EnumName<Enum>& entry : table) {
    if (name == entry.name) {
      *value = entry.value;
      return true;
    }
  }
  return false;
}

template <typename Enum, std::size_t N>
std::string NameList(const EnumName<Enum> (&table)[N]) {
  std::string list;
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) list += i + 1 == N ? " or " : ", ";
    list += table[i].name;
  }
  return list;
}

}  // namespace slds

#endif  // SLDS_BASE_ENUM_NAMES_H_
