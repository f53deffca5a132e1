#include "parsers/vrml97/urls.h"

#include <cctype>
#include <filesystem>
#include <system_error>

namespace iface {

namespace fs = std::filesystem;

namespace {
std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// RFC 3986 percent-decoding ("my%20file.wrl").
std::string percentDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}
}  // namespace

UrlTarget classifyUrl(const std::string& url_in, const std::string& base_dir) {
  UrlTarget t;
  std::string url = url_in;
  while (!url.empty() && std::isspace(static_cast<unsigned char>(url.front()))) url.erase(url.begin());
  while (!url.empty() && std::isspace(static_cast<unsigned char>(url.back()))) url.pop_back();
  std::string l = lower(url);
  const std::string kUrn = "urn:web3d:vrml97:node:";
  if (l.rfind(kUrn, 0) == 0) {
    t.kind = UrlTarget::Kind::kBuiltinUrn;
    t.fragment = url.substr(kUrn.size());
    return t;
  }
  std::size_t colon = url.find(':');
  std::size_t slash = url.find('/');
  bool has_scheme = colon != std::string::npos && colon > 1 && (slash == std::string::npos || colon < slash);
  if (has_scheme && l.rfind("file:", 0) != 0) {
    std::string scheme = l.substr(0, colon);
    t.kind = (scheme == "http" || scheme == "https" || scheme == "ftp") ? UrlTarget::Kind::kRemote : UrlTarget::Kind::kOther;
    return t;
  }
  if (l.rfind("file:", 0) == 0) {
    url = url.substr(5);
    if (url.rfind("//", 0) == 0) url = url.substr(2);  // file:///abs -> /abs ; file://host/... unsupported
  }
  std::size_t hash = url.find('#');
  if (hash != std::string::npos) {
    t.fragment = url.substr(hash + 1);
    url = url.substr(0, hash);
  }
  url = percentDecode(url);
  if (url.empty()) {
    t.kind = UrlTarget::Kind::kOther;
    return t;
  }
  fs::path p(url);
  if (p.is_relative()) p = fs::path(base_dir) / p;
  t.kind = UrlTarget::Kind::kLocal;
  t.path = p.lexically_normal().string();
  return t;
}

bool isInsideRoot(const std::string& path, const std::string& root) {
  std::error_code ec;
  fs::path canon = fs::weakly_canonical(path, ec);
  if (ec) return false;
  fs::path r(root);
  auto rel = canon.lexically_relative(r);
  if (rel.empty()) return false;
  auto first = rel.begin();
  return first == rel.end() || *first != "..";
}

}  // namespace iface
