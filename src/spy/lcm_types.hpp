#pragma once
// LCM types read at run time from .lcm files (pev-spy --types DIR): a parser of the LCM type
// language, the fingerprints lcm-gen computes for them (lcmgen.c's lcm_struct_hash, then the
// recursion over nested types that lcm-gen's generated code runs in getHash()), and a generic
// decoder to JSON, so another project's channels decode without its generated code.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace pevsched {

struct LcmMember {
  std::string type;  // a primitive ("int32_t", "string", ...) or a struct's full name "pkg.name"
  std::string name;
  struct Dim {
    bool variable = false;  // LCM_VAR: sized by an earlier integer member
    std::string size;       // as lcm-gen hashes it: the number, or the member's name
    int member = -1;        // variable: that member's index
    int64_t value = 0;      // constant: the size
  };
  std::vector<Dim> dims;
  int line = 0;
};

struct LcmStruct {
  std::string full_name;  // "pkg.name" ("name" without a package)
  std::string file;
  int line = 0;
  std::vector<LcmMember> members;
  int64_t base_hash = 0;  // lcm_struct_hash: member names, primitive types, dimensions
  int64_t fingerprint = 0;
};

class LcmTypes {
 public:
  // Parses every *.lcm file in `dir` (in name order) and resolves them together. False with
  // *error = "FILE:LINE: expected X, got 'Y'" (or another reason) on the first bad file.
  bool LoadDirectory(const std::string& dir, std::string* error);
  // One file's text; Resolve() once every file is added.
  bool AddFile(const std::string& path, std::string_view text, std::string* error);
  bool Resolve(std::string* error);

  const LcmStruct* Find(std::string_view full_name) const;
  const LcmStruct* FindByFingerprint(int64_t fingerprint) const;
  size_t size() const { return structs_.size(); }
  const std::map<std::string, LcmStruct, std::less<>>& structs() const { return structs_; }

  // Decodes one message (fingerprint first) into *out, or only checks it when out is null.
  // The bytes must hold exactly the type, or the type followed by the fleet's auth trailer
  // (auth_envelope.hpp), as our own types' Decode accepts. False for anything else, with no
  // allocation beyond what the bytes can back.
  bool Decode(const void* data, size_t size, nlohmann::json* out, const LcmStruct** type = nullptr) const;

 private:
  std::map<std::string, LcmStruct, std::less<>> structs_;
  std::map<int64_t, const LcmStruct*> by_fingerprint_;
};

}  // namespace pevsched
