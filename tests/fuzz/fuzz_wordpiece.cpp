// Fuzz target: WordPiece vocabularies (stem::semantics::WordPieceTokenizer::loadVocab) and the
// tokenizer: the input is basic-tokenized as text, and an accepted vocabulary encodes a fixed
// phrase and the input itself to ids inside the vocabulary.

#include "fuzz_util.h"
#include "stem/semantics/wordpiece.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = stem::fuzz::asText(data, size);
  stem::semantics::WordPieceTokenizer::basicTokenize(text);
  const std::string path = stem::fuzz::writeScratchFile("vocab.txt", data, size);
  stem::fuzz::expectParsesOrError([&] {
    const auto tokenizer = stem::semantics::WordPieceTokenizer::loadVocab(path);
    for (const std::string_view phrase :
         {std::string_view("A fallen helmet, near the RUBBLE!"), text.substr(0, 512)}) {
      for (const int id : tokenizer.encode(phrase)) {
        if (id < 0 || static_cast<std::size_t>(id) >= tokenizer.vocabSize()) {
          std::fprintf(stderr, "fuzz: token id %d outside the vocabulary\n", id);
          std::abort();
        }
      }
    }
  });
  return 0;
}
