#include "transport/in_process_bus.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <utility>

namespace pevsched {
namespace {

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

uint64_t Fnv1a(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

// A uniform draw in [0, 1) that depends on nothing but its arguments.
double DropDraw(uint64_t seed, int receiver, int sender, const std::string& channel, int64_t index) {
  uint64_t h = SplitMix64(seed);
  for (uint64_t v : {static_cast<uint64_t>(receiver), static_cast<uint64_t>(sender), Fnv1a(channel),
                     static_cast<uint64_t>(index)})
    h = SplitMix64(h ^ v);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

// LcmBus throws std::invalid_argument for a regex LCM rejects: so does this bus.
std::regex Compile(const std::string& channel_regex) {
  try {
    return std::regex(channel_regex);
  } catch (const std::regex_error&) {
    throw std::invalid_argument("bad channel regex '" + channel_regex + "'");
  }
}

int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

// ---- InProcessBus ----

InProcessBus::~InProcessBus() { hub_->Disconnect(this); }

bool InProcessBus::Publish(const std::string& channel, const void* data, size_t size) {
  if (crashed_) throw EndpointCrashed(id_);
  int64_t index = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    index = ++published_[channel];
    if (crash_count_ > 0 && channel == crash_channel_ && index >= crash_count_) crashed_ = true;
  }
  if (crashed_) {
    ready_.notify_all();
    throw EndpointCrashed(id_);
  }
  hub_->Broadcast(id_, channel, data, size, index);
  return true;
}

void InProcessBus::Subscribe(const std::string& channel_regex, MessageHandler handler) {
  std::regex regex = Compile(channel_regex);  // throws before anything changes
  std::lock_guard<std::mutex> lock(mutex_);
  subscriptions_.push_back({std::move(regex), std::move(handler)});
  matches_.clear();
}

const std::vector<size_t>& InProcessBus::MatchesLocked(const std::string& channel) {
  auto it = matches_.find(channel);
  if (it != matches_.end()) return it->second;
  std::vector<size_t> m;
  for (size_t s = 0; s < subscriptions_.size(); ++s)
    if (std::regex_match(channel, subscriptions_[s].regex)) m.push_back(s);
  return matches_.emplace(channel, std::move(m)).first->second;
}

void InProcessBus::Deliver(const std::string& channel,
                           const std::shared_ptr<const std::vector<uint8_t>>& bytes, int sender,
                           int64_t index) {
  if (crashed_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::vector<size_t>& handlers = MatchesLocked(channel);
    if (handlers.empty()) return;
    if (drop_probability_ > 0.0) {
      auto dm = drop_matches_.find(channel);
      if (dm == drop_matches_.end())
        dm = drop_matches_.emplace(channel, std::regex_match(channel, drop_channels_)).first;
      if (dm->second && DropDraw(drop_seed_, id_, sender, channel, index) < drop_probability_) {
        ++dropped_;
        return;
      }
    }
    queue_.push_back({channel, NowUtime(), bytes, handlers});
  }
  ready_.notify_one();
}

int InProcessBus::Handle(int timeout_ms) {
  std::deque<Pending> batch;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    auto ready = [&] { return !queue_.empty() || crashed_; };
    if (timeout_ms < 0) ready_.wait(lock, ready);
    else ready_.wait_for(lock, std::chrono::milliseconds(timeout_ms), ready);
    if (crashed_) throw EndpointCrashed(id_);
    batch.swap(queue_);
  }
  int handled = 0;
  std::exception_ptr failure;
  while (!batch.empty() && !failure) {
    const Pending& p = batch.front();
    const ReceivedMessage msg{p.channel, p.receive_utime, p.bytes->data(), p.bytes->size()};
    for (size_t s : p.handlers) {
      MessageHandler* handler = nullptr;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        handler = &subscriptions_[s].handler;
      }
      try {
        (*handler)(msg);
      } catch (...) {
        if (!failure) failure = std::current_exception();
      }
    }
    batch.pop_front();
    ++handled;
  }
  if (failure) {
    std::lock_guard<std::mutex> lock(mutex_);  // what was not dispatched stays queued, in order
    queue_.insert(queue_.begin(), std::make_move_iterator(batch.begin()), std::make_move_iterator(batch.end()));
    std::rethrow_exception(failure);
  }
  return handled;
}

void InProcessBus::SetDrop(double probability, uint64_t seed, const std::string& channel_regex) {
  std::regex regex = Compile(channel_regex);
  std::lock_guard<std::mutex> lock(mutex_);
  drop_probability_ = probability;
  drop_seed_ = seed;
  drop_channels_ = std::move(regex);
  drop_matches_.clear();
}

void InProcessBus::Crash() {
  crashed_ = true;
  ready_.notify_all();
}

void InProcessBus::CrashAtPublish(const std::string& channel, int64_t count) {
  std::lock_guard<std::mutex> lock(mutex_);
  crash_channel_ = channel;
  crash_count_ = count;
}

int InProcessBus::subscriptions() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(subscriptions_.size());
}

int64_t InProcessBus::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

// ---- InProcessHub ----

std::unique_ptr<InProcessBus> InProcessHub::Connect() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::unique_ptr<InProcessBus> bus(new InProcessBus(this, next_id_++));
  endpoints_.push_back(bus.get());
  return bus;
}

void InProcessHub::Inject(const std::string& channel, const void* data, size_t size) {
  int64_t index = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    index = ++injected_;
  }
  Broadcast(-1, channel, data, size, index);
}

void InProcessHub::Broadcast(int sender, const std::string& channel, const void* data, size_t size,
                             int64_t index) {
  const auto* b = static_cast<const uint8_t*>(data);
  auto bytes = std::make_shared<const std::vector<uint8_t>>(b, b + size);
  std::lock_guard<std::mutex> lock(mutex_);
  for (InProcessBus* e : endpoints_)
    if (e->id() != sender) e->Deliver(channel, bytes, sender, index);
}

void InProcessHub::Disconnect(InProcessBus* endpoint) {
  std::lock_guard<std::mutex> lock(mutex_);
  endpoints_.erase(std::remove(endpoints_.begin(), endpoints_.end(), endpoint), endpoints_.end());
}

}  // namespace pevsched
