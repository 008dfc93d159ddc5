#include "transport/lcm_bus.hpp"

#include <lcm/lcm-cpp.hpp>

#include <cstdlib>
#include <stdexcept>
#include <utility>

namespace pevsched {

namespace detail {
struct LcmSubscription {
  std::exception_ptr* pending = nullptr;  // the owning bus's parked handler exception
  MessageHandler handler;
};
}  // namespace detail

namespace {

std::string ResolveUrl(const std::string& url) {
  if (!url.empty()) return url;
  const char* env = std::getenv("LCM_DEFAULT_URL");
  return env ? env : "";
}

// Called by LCM's C dispatcher: nothing may propagate through the C frames, so a handler's
// exception is parked and rethrown by Handle(). Later handlers still see the message.
void Dispatch(const lcm_recv_buf_t* rbuf, const char* channel, void* user) {
  auto* sub = static_cast<detail::LcmSubscription*>(user);
  try {
    ReceivedMessage msg{channel, rbuf->recv_utime, rbuf->data, rbuf->data_size};
    sub->handler(msg);
  } catch (...) {
    if (!*sub->pending) *sub->pending = std::current_exception();
  }
}

}  // namespace

LcmBus::LcmBus(const std::string& url, LcmBusOptions options)
    : url_(ResolveUrl(url)), options_(options), lcm_(std::make_unique<lcm::LCM>(url_)) {}

LcmBus::~LcmBus() = default;

bool LcmBus::good() const { return lcm_->good(); }

int LcmBus::fileno() const { return good() ? lcm_get_fileno(lcm_->getUnderlyingLCM()) : -1; }

bool LcmBus::Publish(const std::string& channel, const void* data, size_t size) {
  if (!good() || size > 0xffffffffu) return false;
  return lcm_->publish(channel, data, static_cast<unsigned int>(size)) == 0;
}

// The C API is used for subscribing because 1.3.1's C++ wrapper hides the NULL that
// lcm_subscribe returns for a bad regex, and setQueueCapacity then dereferences it.
void LcmBus::Subscribe(const std::string& channel_regex, MessageHandler handler) {
  if (!good()) throw std::invalid_argument("LcmBus::Subscribe: LCM is not initialised");
  auto sub = std::make_unique<detail::LcmSubscription>();
  sub->pending = &pending_;
  sub->handler = std::move(handler);
  lcm_subscription_t* c_sub =
      lcm_subscribe(lcm_->getUnderlyingLCM(), channel_regex.c_str(), &Dispatch, sub.get());
  if (!c_sub) throw std::invalid_argument("LCM rejected channel regex '" + channel_regex + "'");
  lcm_subscription_set_queue_capacity(c_sub, options_.queue_capacity);
  subscriptions_.push_back(std::move(sub));
}

int LcmBus::Handle(int timeout_ms) {
  if (!good()) return -1;
  int status = timeout_ms < 0 ? (lcm_->handle() == 0 ? 1 : -1) : lcm_->handleTimeout(timeout_ms);
  int handled = 0;
  while (status > 0) {
    ++handled;
    if (pending_ || handled >= options_.max_per_handle) break;
    status = lcm_->handleTimeout(0);
  }
  if (pending_) std::rethrow_exception(std::exchange(pending_, nullptr));
  return (status < 0 && handled == 0) ? -1 : handled;
}

}  // namespace pevsched
