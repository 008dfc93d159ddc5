#pragma once
// grid.signals and the openadr: section of a fleet config (docs/config.md, docs/openadr.md).
#include <string>

#include "grid_signal/openadr_events.hpp"
#include "grid_signal/signal_schedule.hpp"

namespace pevsched {

// The price tariff a station names to take the grid signal's PRICE (station.tariff).
inline constexpr const char* kGridSignalTariff = "grid_signal";

enum class SignalSource {
  kFile,      // P(t) = grid.transformer_kw minus the house loads (docs/design.md §3.2)
  kOpenAdr3,  // P(t) and grid prices from the signal file pev-signals keeps
};

struct OpenAdrOptions {
  std::string url, token_url, program;
  std::string client_id, client_secret;  // or from credentials_file
  std::string signal_file;               // written by pev-signals, read by every horizon
  double poll_interval_s = 30.0;
  double timeout_s = 2.0;
  std::string fallback_tariff = "nl_day_ahead";  // grid_signal stations where no PRICE is in force
  EventRules rules;     // program, cap and price limits, currency
  SignalPolicy policy;  // default cap, safe cap, staleness
};

}  // namespace pevsched
