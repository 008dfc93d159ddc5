#include "fleet/lying_bus.hpp"

#include <vector>

#include "pev/flux_t.hpp"
#include "pev/gradient_t.hpp"

namespace pevsched {
namespace {

template <class T>
std::vector<uint8_t> Reencoded(const T& msg) {
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

}  // namespace

bool LyingBus::Publish(const std::string& channel, const void* data, size_t size) {
  const int len = static_cast<int>(size);
  if (channel == channels_.gradient) {
    pev::gradient_t g;
    if (g.decode(data, 0, len) == len) {
      for (double& v : g.z) v *= factor_;
      ++lies_;
      const std::vector<uint8_t> lie = Reencoded(g);
      return inner_.Publish(channel, lie.data(), lie.size());
    }
  } else if (channel == channels_.flux) {
    pev::flux_t f;
    if (f.decode(data, 0, len) == len) {
      for (auto* rows : {&f.cumulative, &f.last})
        for (auto& row : *rows)
          for (double& v : row) v *= factor_;
      ++lies_;
      const std::vector<uint8_t> lie = Reencoded(f);
      return inner_.Publish(channel, lie.data(), lie.size());
    }
  }
  return inner_.Publish(channel, data, size);
}

}  // namespace pevsched
