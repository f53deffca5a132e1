// Number text: the shortest decimal text that reads back to the same value (IEEE round trip),
// used everywhere a number is printed so that output is deterministic and lossless.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace iface {

// Appends the shortest text that parses back to exactly `v` (std::to_chars, shortest form).
// Integral values print without a decimal point ("1", not "1.0"). Non-finite values print as
// "0" would lose data, so callers must not pass them; they print as "nan"/"inf" for debugging.
void appendFloat(std::string& out, float v);
// The same without the 0 before the point ("-.42181", ".5"): the float syntax of VRML97 clause 5.3
// allows it (the packed number lists of a baked face, WriteOptions::pack_numbers).
void appendFloatPacked(std::string& out, float v);
void appendDouble(std::string& out, double v);
void appendInt(std::string& out, std::int64_t v);
void appendHex(std::string& out, std::uint32_t v);  // "0x" + upper-case hex digits
std::string formatFloat(float v);
std::string formatDouble(double v);

// Quotes a string for VRML97 (clause 5.9 SFString: '"' and '\' are escaped with '\').
void appendQuoted(std::string& out, const std::string& s);
// JSON string quoting (RFC 8259 section 7), for --json outputs and the glTF JSON.
void appendJsonString(std::string& out, std::string_view s);

// True when the bytes are well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, at most
// U+10FFFF).
bool isUtf8(std::string_view s);
// The text as UTF-8: well-formed sequences are kept, and every other byte is read as Latin-1
// (ISO 8859-1, what files that are not UTF-8 mostly hold) and encoded as that code point.
std::string toUtf8(std::string_view s);

}  // namespace iface
