#include "stem/semantics/wordpiece.h"

#include <fstream>

#include "stem/core/error.h"

namespace stem::semantics {

namespace {

using CodePoints = std::vector<char32_t>;

// Decodes UTF-8; malformed sequences are skipped byte by byte.
CodePoints decodeUtf8(std::string_view text) {
  CodePoints out;
  out.reserve(text.size());
  std::size_t i = 0;
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  while (i < text.size()) {
    const unsigned char c = byte(i);
    int length = 0;
    char32_t cp = 0;
    if (c < 0x80) {
      length = 1;
      cp = c;
    } else if ((c & 0xe0) == 0xc0) {
      length = 2;
      cp = c & 0x1f;
    } else if ((c & 0xf0) == 0xe0) {
      length = 3;
      cp = c & 0x0f;
    } else if ((c & 0xf8) == 0xf0) {
      length = 4;
      cp = c & 0x07;
    } else {
      ++i;
      continue;
    }
    bool ok = i + static_cast<std::size_t>(length) <= text.size();
    for (int k = 1; ok && k < length; ++k) {
      const unsigned char next = byte(i + static_cast<std::size_t>(k));
      if ((next & 0xc0) != 0x80) {
        ok = false;
      } else {
        cp = (cp << 6) | (next & 0x3f);
      }
    }
    static constexpr char32_t kMinForLength[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (!ok || cp < kMinForLength[length] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) {
      ++i;
      continue;
    }
    out.push_back(cp);
    i += static_cast<std::size_t>(length);
  }
  return out;
}

void appendUtf8(char32_t cp, std::string& out) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xc0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xe0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else {
    out += static_cast<char>(0xf0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3f));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  }
}

std::string encodeUtf8(const CodePoints& cps) {
  std::string out;
  for (char32_t cp : cps) appendUtf8(cp, out);
  return out;
}

bool isWhitespace(char32_t c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == 0x00a0 || c == 0x1680 ||
         (c >= 0x2000 && c <= 0x200a) || c == 0x202f || c == 0x205f || c == 0x3000;
}

bool isControl(char32_t c) {
  if (c == '\t' || c == '\n' || c == '\r') return false;
  return c < 0x20 || (c >= 0x7f && c <= 0x9f) || c == 0x00ad || (c >= 0x200b && c <= 0x200f) ||
         (c >= 0x202a && c <= 0x202e) || (c >= 0x2060 && c <= 0x2064) || c == 0xfeff;
}

bool isPunctuation(char32_t c) {
  if ((c >= 33 && c <= 47) || (c >= 58 && c <= 64) || (c >= 91 && c <= 96) ||
      (c >= 123 && c <= 126)) {
    return true;
  }
  return c == 0x00a1 || c == 0x00a7 || c == 0x00ab || c == 0x00b6 || c == 0x00b7 || c == 0x00bb ||
         c == 0x00bf || c == 0x037e || c == 0x0387 || (c >= 0x2010 && c <= 0x2027) ||
         (c >= 0x2030 && c <= 0x2043) || (c >= 0x2045 && c <= 0x2051) ||
         (c >= 0x2053 && c <= 0x205e) || (c >= 0x3001 && c <= 0x3003) ||
         (c >= 0x3008 && c <= 0x3011) || (c >= 0x3014 && c <= 0x301f) ||
         (c >= 0xff01 && c <= 0xff03) || (c >= 0xff05 && c <= 0xff0a) ||
         (c >= 0xff0c && c <= 0xff0f) || c == 0xff1a || c == 0xff1b || c == 0xff1f || c == 0xff20 ||
         (c >= 0xff3b && c <= 0xff3d) || c == 0xff3f || c == 0xff5b || c == 0xff5d;
}

bool isCjk(char32_t c) {
  return (c >= 0x4e00 && c <= 0x9fff) || (c >= 0x3400 && c <= 0x4dbf) ||
         (c >= 0x20000 && c <= 0x2a6df) || (c >= 0x2a700 && c <= 0x2b73f) ||
         (c >= 0x2b740 && c <= 0x2b81f) || (c >= 0x2b820 && c <= 0x2ceaf) ||
         (c >= 0xf900 && c <= 0xfaff) || (c >= 0x2f800 && c <= 0x2fa1f);
}

char32_t toLower(char32_t c) {
  if (c >= 'A' && c <= 'Z') return c + 32;
  if (c < 0x80) return c;
  if ((c >= 0x00c0 && c <= 0x00de) && c != 0x00d7) return c + 32;
  if (c == 0x0130) return 'i';  // İ lower-cases to i + combining dot above
  if (c >= 0x0100 && c <= 0x0137) return c | 1u;
  if (c >= 0x0139 && c <= 0x0148) return (c % 2 == 1) ? c + 1 : c;
  if (c >= 0x014a && c <= 0x0177) return c | 1u;
  if (c == 0x0178) return 0x00ff;
  if (c >= 0x0179 && c <= 0x017e) return (c % 2 == 1) ? c + 1 : c;
  if (c >= 0x0391 && c <= 0x03a9 && c != 0x03a2) return c + 32;  // Greek capitals
  if (c >= 0x0410 && c <= 0x042f) return c + 32;                 // Cyrillic А-Я
  if (c >= 0x0400 && c <= 0x040f) return c + 80;                 // Cyrillic Ѐ-Џ
  return c;
}

// Base letter of a precomposed lower-case Latin letter (NFD without the combining mark), or the
// letter itself when it has no canonical decomposition.
char32_t stripAccent(char32_t c) {
  if (c < 0x00e0 || c > 0x017f) return c;
  if (c <= 0x00ff) {
    static constexpr char kLatin1[] =
        // U+00E0..U+00FF: àáâãäåæçèéêëìíîïðñòóôõö÷øùúûüýþÿ
        "aaaaaa\0ceeeeiiii\0nooooo\0\0uuuuy\0y";
    static_assert(sizeof(kLatin1) - 1 == 0x20, "one entry per code point of U+00E0..U+00FF");
    const char base = kLatin1[c - 0x00e0];
    return base == '\0' ? c : static_cast<char32_t>(base);
  }
  // U+0100..U+017F, two entries (upper, lower) per letter; '\0' = no decomposition.
  static constexpr char kLatinA[] =
      "aaaaaaccccccccdd\0\0eeeeeeeeeegggggggghh\0\0iiiiiiiii\0\0\0jjkk\0llllll\0\0\0\0"
      "nnnnnn\0\0\0oooooo\0\0rrrrrrsssssssstttt\0\0uuuuuuuuuuuuwwyyyzzzzzz\0";
  static_assert(sizeof(kLatinA) - 1 == 0x80, "one entry per code point of Latin Extended-A");
  const char base = kLatinA[c - 0x0100];
  return base == '\0' ? c : static_cast<char32_t>(base);
}

bool isCombiningMark(char32_t c) { return c >= 0x0300 && c <= 0x036f; }

}  // namespace

WordPieceTokenizer WordPieceTokenizer::loadVocab(const std::string& path) {
  std::ifstream file(path);
  if (!file) fail(path, ": cannot open vocabulary file");
  std::vector<std::string> vocab;
  std::string line;
  while (std::getline(file, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    vocab.push_back(line);
  }
  if (file.bad()) fail(path, ": cannot read vocabulary file");
  return WordPieceTokenizer(std::move(vocab), path);
}

WordPieceTokenizer::WordPieceTokenizer(std::vector<std::string> vocab, const std::string& source)
    : vocab_(std::move(vocab)) {
  if (vocab_.empty()) fail(source, ": vocabulary is empty");
  for (std::size_t i = 0; i < vocab_.size(); ++i) {
    if (vocab_[i].empty()) fail(source, ":", i + 1, ": empty token");
    if (!ids_.emplace(vocab_[i], static_cast<int>(i)).second) {
      fail(source, ":", i + 1, ": duplicate token '", vocab_[i], "'");
    }
  }
  for (const char* special : {"[CLS]", "[SEP]", "[UNK]"}) {
    if (!ids_.count(special)) {
      fail(source, ": vocabulary lacks the special token ", special,
           " (a BERT vocab.txt has [PAD], [UNK], [CLS], [SEP], [MASK])");
    }
  }
  cls_id_ = ids_.at("[CLS]");
  sep_id_ = ids_.at("[SEP]");
  unk_id_ = ids_.at("[UNK]");
}

std::vector<std::string> WordPieceTokenizer::basicTokenize(std::string_view text) {
  // Steps 1 and 2: clean and isolate CJK ideographs.
  CodePoints cleaned;
  for (char32_t c : decodeUtf8(text)) {
    if (c == 0 || c == 0xfffd || isControl(c)) continue;
    if (isWhitespace(c)) {
      cleaned.push_back(' ');
    } else if (isCjk(c)) {
      cleaned.push_back(' ');
      cleaned.push_back(c);
      cleaned.push_back(' ');
    } else {
      cleaned.push_back(c);
    }
  }
  // Steps 3 and 4.
  std::vector<std::string> tokens;
  CodePoints current;
  const auto flush = [&] {
    if (!current.empty()) tokens.push_back(encodeUtf8(current));
    current.clear();
  };
  for (char32_t c : cleaned) {
    if (c == ' ') {
      flush();
      continue;
    }
    const char32_t lower = stripAccent(toLower(c));
    if (isCombiningMark(lower)) continue;
    if (isPunctuation(lower)) {
      flush();
      current.push_back(lower);
      flush();
      continue;
    }
    current.push_back(lower);
  }
  flush();
  return tokens;
}

std::vector<std::string> WordPieceTokenizer::wordPieces(const std::string& word) const {
  const CodePoints chars = decodeUtf8(word);
  if (chars.size() > kMaxCharsPerWord) return {vocab_[static_cast<std::size_t>(unk_id_)]};
  std::vector<std::string> pieces;
  std::size_t start = 0;
  while (start < chars.size()) {
    std::size_t end = chars.size();
    std::string match;
    while (end > start) {
      std::string candidate = start > 0 ? "##" : "";
      for (std::size_t k = start; k < end; ++k) appendUtf8(chars[k], candidate);
      if (ids_.count(candidate)) {
        match = std::move(candidate);
        break;
      }
      --end;
    }
    if (match.empty()) return {vocab_[static_cast<std::size_t>(unk_id_)]};
    pieces.push_back(std::move(match));
    start = end;
  }
  return pieces;
}

std::vector<std::string> WordPieceTokenizer::tokenize(std::string_view text) const {
  std::vector<std::string> out;
  for (const auto& word : basicTokenize(text)) {
    for (auto& piece : wordPieces(word)) out.push_back(std::move(piece));
  }
  return out;
}

std::vector<int> WordPieceTokenizer::encode(std::string_view text) const {
  std::vector<int> ids{cls_id_};
  for (const auto& piece : tokenize(text)) ids.push_back(ids_.at(piece));
  ids.push_back(sep_id_);
  return ids;
}

int WordPieceTokenizer::id(const std::string& token) const {
  const auto it = ids_.find(token);
  return it == ids_.end() ? -1 : it->second;
}

}  // namespace stem::semantics
