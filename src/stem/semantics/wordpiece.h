#pragma once
// BERT's uncased tokenizer: basic tokenisation followed by greedy longest-match-first WordPiece.
//
// Basic tokenisation (as BERT's reference BasicTokenizer with do_lower_case = true):
//  1. decode UTF-8 (invalid bytes are dropped), drop NUL, U+FFFD and control characters, map
//     whitespace (incl. Unicode spaces) to ' ';
//  2. put spaces around CJK ideographs;
//  3. split on whitespace; lower-case each word and strip accents (canonical decomposition and
//     removal of combining marks U+0300-U+036F);
//  4. split every punctuation character (ASCII !"#$%&'()*+,-./:;<=>?@[\]^_`{|}~ and the Unicode
//     punctuation blocks) into its own token.
// Scope of the Unicode tables (no ICU): lower-casing covers ASCII, Latin-1, Latin Extended-A,
// Greek and Cyrillic; accent stripping covers the precomposed letters of Latin-1 and Latin
// Extended-A plus combining marks; punctuation covers Latin-1, General Punctuation, CJK symbols
// and full-width forms. That is every character of English label names and phrases.
//
// WordPiece: a word longer than 100 characters is [UNK]; otherwise the longest vocabulary prefix
// is taken, then the longest "##"-prefixed continuation, and so on; if some remainder has no
// match the whole word becomes [UNK].

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace stem::semantics {

class WordPieceTokenizer {
 public:
  static constexpr std::size_t kMaxCharsPerWord = 100;

  /// Reads `vocab.txt` (one token per line, id = 0-based line number). Throws stem::Error naming
  /// the file when it cannot be read, is empty, has an empty or duplicate token, or lacks one of
  /// [CLS], [SEP], [UNK].
  static WordPieceTokenizer loadVocab(const std::string& path);
  /// Same checks; `source` names the vocabulary in messages.
  explicit WordPieceTokenizer(std::vector<std::string> vocab,
                              const std::string& source = "vocabulary");

  /// Step 1-4 above: lower-cased, accent-free words and punctuation marks (UTF-8).
  static std::vector<std::string> basicTokenize(std::string_view text);
  /// WordPiece pieces of one basic token ("##" marks continuations).
  std::vector<std::string> wordPieces(const std::string& word) const;
  /// All pieces of a text, without [CLS]/[SEP].
  std::vector<std::string> tokenize(std::string_view text) const;
  /// Token ids: [CLS] pieces... [SEP].
  std::vector<int> encode(std::string_view text) const;

  std::size_t vocabSize() const { return vocab_.size(); }
  const std::string& token(int id) const { return vocab_.at(static_cast<std::size_t>(id)); }
  /// Id of a token, -1 when absent.
  int id(const std::string& token) const;
  int clsId() const { return cls_id_; }
  int sepId() const { return sep_id_; }
  int unkId() const { return unk_id_; }

 private:
  std::vector<std::string> vocab_;
  std::unordered_map<std::string, int> ids_;
  int cls_id_ = -1;
  int sep_id_ = -1;
  int unk_id_ = -1;
};

}  // namespace stem::semantics
