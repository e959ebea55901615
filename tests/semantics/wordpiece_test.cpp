#include "stem/semantics/wordpiece.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_util.h"

namespace stem {
namespace {

using test::errorOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

using Tokens = std::vector<std::string>;

semantics::WordPieceTokenizer smallVocab() {
  return semantics::WordPieceTokenizer(
      {"[PAD]", "[UNK]",  "[CLS]", "[SEP]",   "un",    "##aff",  "##able", "##ff",
       "want",  "##ed",   "wa",    "running", "run",   "##ning", ",",      "!",
       "cafe",  "resume", "low",   "##er",    "##est", "e",      "##s"},
      "small");
}

TEST(BasicTokenizer, LowerCasesAndSplitsPunctuation) {
  EXPECT_EQ(semantics::WordPieceTokenizer::basicTokenize(" \tHeLLo!how  \n Are yoU?  "),
            (Tokens{"hello", "!", "how", "are", "you", "?"}));
  EXPECT_EQ(semantics::WordPieceTokenizer::basicTokenize("human in earthquake"),
            (Tokens{"human", "in", "earthquake"}));
  EXPECT_EQ(semantics::WordPieceTokenizer::basicTokenize("fire_extinguisher (red), 3.5kg"),
            (Tokens{"fire", "_", "extinguisher", "(", "red", ")", ",", "3", ".", "5kg"}));
  EXPECT_EQ(semantics::WordPieceTokenizer::basicTokenize("don't"), (Tokens{"don", "'", "t"}));
  EXPECT_TRUE(semantics::WordPieceTokenizer::basicTokenize("").empty());
  EXPECT_TRUE(semantics::WordPieceTokenizer::basicTokenize("   \n\t").empty());
}

TEST(BasicTokenizer, StripsAccents) {
  // Precomposed letters (NFC) and decomposed ones (e + U+0301) give the same result.
  EXPECT_EQ(semantics::WordPieceTokenizer::basicTokenize("Café NAÏVE résumé"),
            (Tokens{"cafe", "naive", "resume"}));
  EXPECT_EQ(semantics::WordPieceTokenizer::basicTokenize("Cafe\xcc\x81"), (Tokens{"cafe"}));
  EXPECT_EQ(semantics::WordPieceTokenizer::basicTokenize("Ångström Łódź ÇA"),
            (Tokens{"angstrom", "\xc5\x82odz", "ca"}));  // ł has no decomposition
  EXPECT_EQ(semantics::WordPieceTokenizer::basicTokenize("straße Æsir"),
            (Tokens{"straße", "æsir"}));
  EXPECT_EQ(semantics::WordPieceTokenizer::basicTokenize("İstanbul"), (Tokens{"istanbul"}));
}

TEST(BasicTokenizer, UnicodePunctuationControlAndCjk) {
  EXPECT_EQ(semantics::WordPieceTokenizer::basicTokenize(
                "\xe2\x80\x9cquoted\xe2\x80\x9d \xe2\x80\x94 dash"),
            (Tokens{"\xe2\x80\x9c", "quoted", "\xe2\x80\x9d", "\xe2\x80\x94", "dash"}));
  // Control characters vanish, non-breaking space separates, invalid UTF-8 bytes are dropped.
  EXPECT_EQ(semantics::WordPieceTokenizer::basicTokenize("a\x01"
                                                         "b\xc2\xa0"
                                                         "c\xff"
                                                         "d"),
            (Tokens{"ab", "cd"}));
  // CJK ideographs become single tokens.
  EXPECT_EQ(semantics::WordPieceTokenizer::basicTokenize("ab\xe4\xba\xba\xe5\x9c\xb0"),
            (Tokens{"ab", "\xe4\xba\xba", "\xe5\x9c\xb0"}));
}

TEST(WordPiece, GreedyLongestMatchFirst) {
  const semantics::WordPieceTokenizer tok = smallVocab();
  EXPECT_THAT(tok.wordPieces("unaffable"), ElementsAre("un", "##aff", "##able"));
  EXPECT_THAT(tok.wordPieces("running"), ElementsAre("running"));  // whole word beats run+##ning
  EXPECT_THAT(tok.wordPieces("wanted"), ElementsAre("want", "##ed"));  // "want" beats "wa"
  EXPECT_THAT(tok.wordPieces("lowest"), ElementsAre("low", "##est"));
  EXPECT_THAT(tok.wordPieces("es"), ElementsAre("e", "##s"));
  // A remainder without a match makes the whole word unknown (not a partial split).
  EXPECT_THAT(tok.wordPieces("unwanted"), ElementsAre("[UNK]"));
  EXPECT_THAT(tok.wordPieces("xyz"), ElementsAre("[UNK]"));
  EXPECT_THAT(tok.wordPieces(std::string(101, 'e')), ElementsAre("[UNK]"));
  EXPECT_THAT(tok.tokenize("UNwanted, running!"), ElementsAre("[UNK]", ",", "running", "!"));
  EXPECT_THAT(tok.tokenize("Café résumé lower"), ElementsAre("cafe", "resume", "low", "##er"));
  EXPECT_THAT(tok.encode("want running"), ElementsAre(2, 8, 11, 3));
}

TEST(WordPiece, EncodeAddsClsAndSep) {
  const semantics::WordPieceTokenizer tok = smallVocab();
  EXPECT_THAT(tok.encode(""), ElementsAre(tok.clsId(), tok.sepId()));
  EXPECT_THAT(tok.encode("unaffable zzz"),
              ElementsAre(tok.clsId(), 4, 5, 6, tok.unkId(), tok.sepId()));
  EXPECT_EQ(tok.id("##ed"), 9);
  EXPECT_EQ(tok.id("nothing"), -1);
  EXPECT_EQ(tok.token(8), "want");
}

TEST(WordPiece, RejectsBadVocabularies) {
  EXPECT_THAT(errorOf([] { semantics::WordPieceTokenizer({}, "v.txt"); }),
              HasSubstr("v.txt: vocabulary is empty"));
  EXPECT_THAT(errorOf([] {
                semantics::WordPieceTokenizer({"[UNK]", "[SEP]", "a"}, "v.txt");
              }),
              HasSubstr("lacks the special token [CLS]"));
  EXPECT_THAT(errorOf([] {
                semantics::WordPieceTokenizer({"[CLS]", "[UNK]", "a"}, "v.txt");
              }),
              HasSubstr("[SEP]"));
  EXPECT_THAT(errorOf([] {
                semantics::WordPieceTokenizer({"[CLS]", "[SEP]", "a"}, "v.txt");
              }),
              HasSubstr("[UNK]"));
  EXPECT_THAT(errorOf([] {
                semantics::WordPieceTokenizer({"[CLS]", "[SEP]", "[UNK]", "a", "a"}, "v.txt");
              }),
              HasSubstr("v.txt:5: duplicate token 'a'"));
  EXPECT_THAT(errorOf([] {
                semantics::WordPieceTokenizer({"[CLS]", "", "[SEP]", "[UNK]"}, "v.txt");
              }),
              HasSubstr("v.txt:2: empty token"));
  EXPECT_THAT(errorOf([] { semantics::WordPieceTokenizer::loadVocab("/nonexistent/vocab.txt"); }),
              HasSubstr("/nonexistent/vocab.txt: cannot open"));
}

TEST(WordPiece, LoadsVocabFileWithCrlf) {
  const std::string path = ::testing::TempDir() + "/stem_vocab_test.txt";
  test::writeText(path, "[PAD]\r\n[UNK]\r\n[CLS]\r\n[SEP]\r\ndog\r\n##s\r\n");
  const semantics::WordPieceTokenizer tok = semantics::WordPieceTokenizer::loadVocab(path);
  EXPECT_EQ(tok.vocabSize(), 6u);
  EXPECT_THAT(tok.encode("Dogs"), ElementsAre(2, 4, 5, 3));
  test::writeText(path, "");
  EXPECT_THAT(errorOf([&] { semantics::WordPieceTokenizer::loadVocab(path); }), HasSubstr("empty"));
}

}  // namespace
}  // namespace stem
