#!/usr/bin/env python3
"""Generates the tiny BERT test fixture of stem's semantics tests.

Writes tests/data/semantics/tiny_bert/{config.json, vocab.txt, model.safetensors, expected.json}:
a random BERT (2 layers, hidden 32, 4 heads, intermediate 64) in the Hugging Face file layout, and
the reference last hidden states / mean-pooled embeddings of a few phrases, computed by the plain
PyTorch re-statement of the BERT encoder below (float64 arithmetic on the float32 weights).

The token ids of each phrase are written out by hand here (the expected result of WordPiece on this
vocabulary), so the C++ test checks the tokenizer and the forward pass separately.

Requirements: Debian's python3-torch and python3-numpy
(`scripts/install-deps.sh --with-optional`). Deterministic: seed 20240917; rerunning it rewrites
identical files. Usage: /usr/bin/python3 scripts/make_tiny_bert.py [output_dir]
"""

import json
import math
import os
import struct
import sys

import torch

SEED = 20240917
HIDDEN = 32
LAYERS = 2
HEADS = 4
INTERMEDIATE = 64
MAX_POSITIONS = 24
TYPE_VOCAB = 2
EPS = 1e-12

VOCAB = [
    "[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]",
    ".", ",", "!", "?", "'", "-", "(", ")",
    "a", "the", "in", "an", "of",
    "human", "earth", "##quake", "dog", "blood", "helmet", "rub", "##ble",
    "flash", "##light", "radio", "wall", "ground", "under", "##ground", "mine",
    "cafe", "naive", "##s", "##ing", "un", "##der", "head", "##phone", "##phones",
    "phone", "carpet", "plant", "rope", "toy", "ball", "sofa", "knife", "worker",
]

# (phrase, expected WordPiece tokens without [CLS]/[SEP]).
CASES = [
    ("human in earthquake", ["human", "in", "earth", "##quake"]),
    ("Rubble", ["rub", "##ble"]),
    ("headphones", ["head", "##phones"]),
    ("flashlight", ["flash", "##light"]),
    ("human in an underground mine", ["human", "in", "an", "under", "##ground", "mine"]),
    ("Café, naïve dog!", ["cafe", ",", "naive", "dog", "!"]),
    ("zebra", ["[UNK]"]),
]


def tensor_normal(generator, shape, std, mean=0.0):
    return (torch.randn(*shape, generator=generator, dtype=torch.float64) * std + mean).float()


def make_weights(generator):
    w = {}

    def add(name, shape, std, mean=0.0):
        w["bert." + name] = tensor_normal(generator, shape, std, mean)

    add("embeddings.word_embeddings.weight", (len(VOCAB), HIDDEN), 0.5)
    add("embeddings.position_embeddings.weight", (MAX_POSITIONS, HIDDEN), 0.5)
    add("embeddings.token_type_embeddings.weight", (TYPE_VOCAB, HIDDEN), 0.5)
    add("embeddings.LayerNorm.weight", (HIDDEN,), 0.1, 1.0)
    add("embeddings.LayerNorm.bias", (HIDDEN,), 0.1)
    for i in range(LAYERS):
        p = f"encoder.layer.{i}."
        for part in ("query", "key", "value"):
            add(p + f"attention.self.{part}.weight", (HIDDEN, HIDDEN), 0.3)
            add(p + f"attention.self.{part}.bias", (HIDDEN,), 0.1)
        add(p + "attention.output.dense.weight", (HIDDEN, HIDDEN), 0.2)
        add(p + "attention.output.dense.bias", (HIDDEN,), 0.1)
        add(p + "attention.output.LayerNorm.weight", (HIDDEN,), 0.1, 1.0)
        add(p + "attention.output.LayerNorm.bias", (HIDDEN,), 0.1)
        add(p + "intermediate.dense.weight", (INTERMEDIATE, HIDDEN), 0.3)
        add(p + "intermediate.dense.bias", (INTERMEDIATE,), 0.1)
        add(p + "output.dense.weight", (HIDDEN, INTERMEDIATE), 0.2)
        add(p + "output.dense.bias", (HIDDEN,), 0.1)
        add(p + "output.LayerNorm.weight", (HIDDEN,), 0.1, 1.0)
        add(p + "output.LayerNorm.bias", (HIDDEN,), 0.1)
    # Heads of the pre-training checkpoint that an encoder must ignore.
    w["cls.predictions.bias"] = tensor_normal(generator, (len(VOCAB),), 0.1)
    return w


def layer_norm(x, gamma, beta):
    mean = x.mean(dim=-1, keepdim=True)
    var = ((x - mean) ** 2).mean(dim=-1, keepdim=True)
    return (x - mean) / torch.sqrt(var + EPS) * gamma + beta


def gelu(x):
    return 0.5 * x * (1.0 + torch.erf(x / math.sqrt(2.0)))


def bert_forward(w, ids):
    """Last hidden state [tokens, hidden] of BERT for one sequence, token type 0."""
    g = {k: v.double() for k, v in w.items()}
    n = len(ids)
    x = (g["bert.embeddings.word_embeddings.weight"][ids]
         + g["bert.embeddings.position_embeddings.weight"][:n]
         + g["bert.embeddings.token_type_embeddings.weight"][0])
    x = layer_norm(x, g["bert.embeddings.LayerNorm.weight"], g["bert.embeddings.LayerNorm.bias"])
    d = HIDDEN // HEADS
    for i in range(LAYERS):
        p = f"bert.encoder.layer.{i}."

        def linear(inp, name):
            return inp @ g[p + name + ".weight"].T + g[p + name + ".bias"]

        q = linear(x, "attention.self.query").view(n, HEADS, d).transpose(0, 1)
        k = linear(x, "attention.self.key").view(n, HEADS, d).transpose(0, 1)
        v = linear(x, "attention.self.value").view(n, HEADS, d).transpose(0, 1)
        scores = q @ k.transpose(1, 2) / math.sqrt(d)
        context = (torch.softmax(scores, dim=-1) @ v).transpose(0, 1).reshape(n, HIDDEN)
        a = layer_norm(linear(context, "attention.output.dense") + x,
                       g[p + "attention.output.LayerNorm.weight"],
                       g[p + "attention.output.LayerNorm.bias"])
        h = gelu(linear(a, "intermediate.dense"))
        x = layer_norm(linear(h, "output.dense") + a, g[p + "output.LayerNorm.weight"],
                       g[p + "output.LayerNorm.bias"])
    return x


def write_safetensors(path, tensors):
    header = {"__metadata__": {"format": "pt", "generator": "scripts/make_tiny_bert.py"}}
    offset = 0
    blobs = []
    for name in sorted(tensors):
        t = tensors[name].contiguous()
        data = t.numpy().astype("<f4").tobytes()
        header[name] = {"dtype": "F32", "shape": list(t.shape),
                        "data_offsets": [offset, offset + len(data)]}
        blobs.append(data)
        offset += len(data)
    text = json.dumps(header, separators=(",", ":")).encode("utf-8")
    text += b" " * ((8 - len(text) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for blob in blobs:
            f.write(blob)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        here, "..", "tests", "data", "semantics", "tiny_bert")
    os.makedirs(out, exist_ok=True)
    generator = torch.Generator().manual_seed(SEED)
    weights = make_weights(generator)

    with open(os.path.join(out, "vocab.txt"), "w", encoding="utf-8") as f:
        f.write("\n".join(VOCAB) + "\n")
    config = {
        "architectures": ["BertForMaskedLM"], "model_type": "bert",
        "attention_probs_dropout_prob": 0.1, "hidden_dropout_prob": 0.1,
        "hidden_act": "gelu", "hidden_size": HIDDEN, "initializer_range": 0.02,
        "intermediate_size": INTERMEDIATE, "layer_norm_eps": EPS,
        "max_position_embeddings": MAX_POSITIONS, "num_attention_heads": HEADS,
        "num_hidden_layers": LAYERS, "pad_token_id": 0, "position_embedding_type": "absolute",
        "type_vocab_size": TYPE_VOCAB, "vocab_size": len(VOCAB),
    }
    with open(os.path.join(out, "config.json"), "w") as f:
        json.dump(config, f, indent=2)
        f.write("\n")
    write_safetensors(os.path.join(out, "model.safetensors"), weights)

    index = {tok: i for i, tok in enumerate(VOCAB)}
    cases = []
    for phrase, tokens in CASES:
        ids = [index["[CLS]"]] + [index[t] for t in tokens] + [index["[SEP]"]]
        hidden = bert_forward(weights, ids)
        cases.append({
            "phrase": phrase, "tokens": tokens, "ids": ids,
            "last_hidden": [[round(float(v), 7) for v in row] for row in hidden],
            "pooled": [round(float(v), 7) for v in hidden.mean(dim=0)],
        })
    with open(os.path.join(out, "expected.json"), "w", encoding="utf-8") as f:
        json.dump({"seed": SEED, "cases": cases}, f, indent=1, ensure_ascii=False)
        f.write("\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
