#ifndef SEEKMAP_TOOLS_EVAL_JSON_WRITER_H_
#define SEEKMAP_TOOLS_EVAL_JSON_WRITER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace seekmap::eval {

// Minimal JSON writer (2-space indentation) for the tools' --json reports.
class JsonWriter {
 public:
  void BeginObject() { Open('{'); }
  void EndObject() { Close('}'); }
  void BeginArray() { Open('['); }
  void EndArray() { Close(']'); }
  void Key(const std::string& key) {
    Separate();
    out_ += Quote(key);
    out_ += ": ";
    after_key_ = true;
  }
  void String(const std::string& value) { Raw(Quote(value)); }
  void Uint(uint64_t value) { Raw(absl::StrCat(value)); }
  void Int(int64_t value) { Raw(absl::StrCat(value)); }
  void Fixed(double value, int decimals) { Raw(absl::StrFormat("%.*f", decimals, value)); }
  void Bool(bool value) { Raw(value ? "true" : "false"); }
  void Null() { Raw("null"); }
  const std::string& str() const { return out_; }

 private:
  static std::string Quote(const std::string& s) {
    std::string q = "\"";
    for (const char c : s) {
      switch (c) {
        case '"':
          q += "\\\"";
          break;
        case '\\':
          q += "\\\\";
          break;
        case '\n':
          q += "\\n";
          break;
        case '\r':
          q += "\\r";
          break;
        case '\t':
          q += "\\t";
          break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) {
            q += absl::StrFormat("\\u%04x", static_cast<unsigned>(c));
          } else {
            q += c;
          }
      }
    }
    q += '"';
    return q;
  }
  // Comma and newline before an element, unless it follows its key.
  void Separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (counts_.empty()) return;
    if (counts_.back()++ > 0) out_ += ',';
    out_ += '\n';
    out_.append(2 * counts_.size(), ' ');
  }
  void Raw(const std::string& text) {
    Separate();
    out_ += text;
  }
  void Open(char bracket) {
    Separate();
    out_ += bracket;
    counts_.push_back(0);
  }
  void Close(char bracket) {
    const bool had_elements = counts_.back() > 0;
    counts_.pop_back();
    if (had_elements) {
      out_ += '\n';
      out_.append(2 * counts_.size(), ' ');
    }
    out_ += bracket;
  }

  std::string out_;
  std::vector<int> counts_;
  bool after_key_ = false;
};

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_JSON_WRITER_H_
