// horizon_t's signal record (msgs/horizon_t.lcm, protocol/signal_record.hpp): the record by name
// survives the wire, the screen drops an incoherent one, and the message stays small.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "protocol/codec.hpp"
#include "protocol/signal_record.hpp"
#include "transport/messages.hpp"

namespace pevsched {
namespace {

using namespace pevsched::testing;

DropReason ScreenOf(const pev::horizon_t& h) {
  std::vector<uint8_t> buf = Encode(h);
  if (buf.empty()) return DropReason::kUndecodable;  // refused by Encode's shape check
  ReceivedMessage m{"PEV_HORIZON", 0, buf.data(), buf.size()};
  pev::horizon_t out;
  return Screen(m, Filter(), &out);
}

pev::horizon_t Signalled() {
  pev::horizon_t h = MakeSignalledHorizon();
  h.header = Header(5, 0, 0);
  return h;
}

TEST(SignalRecord, TheRecordByNameSurvivesTheWire) {
  const double none = std::nan("");
  const SignalRecord sent{true, {"safe", "event", "safe", "default"}, {"", "e-1", "", ""}, {"", "", "", ""},
                          {15, 10, 15, 15}, {none, none, none, none}};
  pev::horizon_t h = MakeHorizon();
  ASSERT_TRUE(SetSignalRecord(sent, &h));
  const std::vector<uint8_t> buf = Encode(h);
  ASSERT_FALSE(buf.empty());
  pev::horizon_t back;
  ASSERT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  ASSERT_TRUE(ShapeOk(back) && ValuesOk(back));
  const SignalRecord got = SignalRecordOf(back);
  EXPECT_EQ(got.stale, sent.stale);
  EXPECT_EQ(got.cap_source, sent.cap_source);
  EXPECT_EQ(got.cap_event, sent.cap_event);
  EXPECT_EQ(got.price_event, sent.price_event);
  EXPECT_EQ(got.cap_kw, sent.cap_kw);
  EXPECT_EQ(got.price_per_kwh.size(), 4u);
  for (double p : got.price_per_kwh) EXPECT_TRUE(std::isnan(p)) << "a stale signal has no price";
  // The file's record is every slot CAP_FILE, and reads back as the empty record.
  pev::horizon_t f = MakeHorizon();
  EXPECT_EQ(f.cap_source, std::vector<int8_t>(4, pev::horizon_t::CAP_FILE));
  EXPECT_TRUE(SignalRecordOf(f).cap_source.empty());
}

TEST(SignalRecord, EachEventIsNamedOnceInTheTable) {
  const pev::horizon_t h = MakeSignalledHorizon();
  EXPECT_EQ(h.event_id, (std::vector<std::string>{"cut-7", "tariff-2"}));
  EXPECT_EQ(h.num_events, 2);
  EXPECT_EQ(h.cap_event, (std::vector<int16_t>{-1, 0, 0, -1}));
  EXPECT_EQ(h.price_event, (std::vector<int16_t>{-1, -1, 1, 1}));
  EXPECT_EQ(h.cap_source, (std::vector<int8_t>{pev::horizon_t::CAP_DEFAULT, pev::horizon_t::CAP_EVENT,
                                               pev::horizon_t::CAP_EVENT, pev::horizon_t::CAP_DEFAULT}));
}

TEST(SignalRecord, ARecordOfTheWrongSizeOrAnUnknownSourceIsRefused) {
  pev::horizon_t h = MakeHorizon();
  const std::vector<double> caps = {60, 60, 60, 60}, prices(4, std::nan(""));
  EXPECT_FALSE(SetSignalRecord({false, {"event"}, {"e"}, {""}, {60}, {0.1}}, &h));  // 1 slot of 4
  EXPECT_FALSE(SetSignalRecord({false, {"event", "sun", "default", "default"}, {"e", "", "", ""}, {"", "", "", ""},
                                caps, prices},
                               &h));
  // A signalled record without the values the stations plan with
  // (docs/openadr.md "One signal per horizon").
  EXPECT_FALSE(SetSignalRecord({false, {"event", "default", "default", "default"}, {"e", "", "", ""},
                                {"", "", "", ""}, {}, {}},
                               &h));
  EXPECT_TRUE(h.cap_source.empty() && h.event_id.empty());
  EXPECT_TRUE(Encode(h).empty()) << "a horizon without its record is not sent";
}

TEST(SignalRecord, TheScreenDropsAnIncoherentRecord) {
  EXPECT_EQ(ScreenOf(Signalled()), DropReason::kNone);
  const std::vector<void (*)(pev::horizon_t&)> breaks = {
      [](pev::horizon_t& h) { h.cap_source[0] = 4; },                             // no such code
      [](pev::horizon_t& h) { h.cap_source[0] = pev::horizon_t::CAP_FILE; },      // file in a signalled horizon
      [](pev::horizon_t& h) { h.cap_event[0] = 1; },                              // an event for the default cap
      [](pev::horizon_t& h) { h.cap_event[1] = -1; },                             // an event cap without its event
      [](pev::horizon_t& h) { h.cap_event[1] = 2; },                              // past the table
      [](pev::horizon_t& h) { h.price_event[0] = -2; },
      [](pev::horizon_t& h) { h.price_event[0] = 2; },
      [](pev::horizon_t& h) { h.signal_stale = 1; },                              // a stale signal has no price
      [](pev::horizon_t& h) { h.signal_stale = 2; },
      [](pev::horizon_t& h) { h.cap_source[0] = pev::horizon_t::CAP_SAFE; },      // the safe cap only when stale
      [](pev::horizon_t& h) { h.event_id[0] = ""; },
      [](pev::horizon_t& h) { h.event_id[0] = "\xC0\xAF"; },
      [](pev::horizon_t& h) { h.event_id[0] = std::string(257, 'e'); },
      [](pev::horizon_t& h) { h.signal_cap_kw[1] = -1.0; },                       // a negative cap
      [](pev::horizon_t& h) { h.signal_cap_kw[1] = 2e6; },                        // beyond any power
      [](pev::horizon_t& h) { h.grid_price[0] = 0.2; },                           // a price without its event
  };
  for (size_t i = 0; i < breaks.size(); ++i) {
    pev::horizon_t h = Signalled();
    breaks[i](h);
    EXPECT_EQ(ScreenOf(h), DropReason::kOutOfRange) << "break " << i;
  }
  // A table longer than two events per slot, or sizes that disagree, is no message at all.
  pev::horizon_t h = Signalled();
  h.event_id.assign(9, "e");
  h.num_events = 9;
  EXPECT_FALSE(ShapeOk(h));
  h = Signalled();
  h.cap_event.pop_back();
  EXPECT_FALSE(ShapeOk(h));
  h = Signalled();
  h.grid_price.pop_back();
  EXPECT_FALSE(ShapeOk(h));
  // The file's horizon carries no values: a cap there is no signal of anyone's.
  pev::horizon_t file = MakeHorizon();
  file.header = Header(5, 0, 0);
  EXPECT_EQ(ScreenOf(file), DropReason::kNone);
  file.signal_cap_kw[0] = 60.0;
  EXPECT_EQ(ScreenOf(file), DropReason::kOutOfRange);
  file = MakeHorizon();
  file.header = Header(5, 0, 0);
  file.grid_price[2] = std::nan("");
  EXPECT_NE(ScreenOf(file), DropReason::kNone);
}

// What a station plans with: the announcement's signal on its slots, as ExpandSignal gave it to
// the grid (the codes back to sources, the table back to ids, no price where no event set one).
TEST(SignalRecord, TheAnnouncedSignalIsTheGridsSlotSignal) {
  const std::optional<SlotSignal> s = AnnouncedSignal(MakeSignalledHorizon());
  ASSERT_TRUE(s.has_value());
  EXPECT_FALSE(s->stale);
  EXPECT_EQ(s->cap_kw, (std::vector<double>{60, 25, 25, 60}));
  EXPECT_EQ(s->cap_source, (std::vector<CapSource>{CapSource::kDefault, CapSource::kEvent, CapSource::kEvent,
                                                   CapSource::kDefault}));
  EXPECT_EQ(s->cap_event, (std::vector<std::string>{"", "cut-7", "cut-7", ""}));
  EXPECT_EQ(s->price_event, (std::vector<std::string>{"", "", "tariff-2", "tariff-2"}));
  ASSERT_EQ(s->price_per_kwh.size(), 4u);
  EXPECT_TRUE(std::isnan(s->price_per_kwh[0]) && std::isnan(s->price_per_kwh[1]));
  EXPECT_EQ(s->price_per_kwh[2], 0.31);
  EXPECT_EQ(s->price_per_kwh[3], 0.31);
  EXPECT_FALSE(AnnouncedSignal(MakeHorizon()).has_value()) << "grid.signals: file announces no signal";
}

// A long event id is cut as plan reasons are, so the announcement still passes every screen.
TEST(SignalRecord, ALongEventIdIsCutToFit) {
  pev::horizon_t h = MakeHorizon();
  h.header = Header(5, 0, 0);
  const std::string id(400, 'x');
  ASSERT_TRUE(SetSignalRecord({false, {"event", "event", "default", "default"}, {id, id, "", ""}, {"", "", "", ""},
                               {10, 10, 60, 60}, std::vector<double>(4, std::nan(""))},
                              &h));
  EXPECT_EQ(h.event_id, std::vector<std::string>{FitText(id)});
  EXPECT_LE(h.event_id[0].size(), kMaxTextBytes);
  EXPECT_EQ(ScreenOf(h), DropReason::kNone);
}

// The whole message, counted from msgs/*.lcm's layout (not from the encoder): fingerprint 8,
// header 32, slots 4, P(t) 8 T, seed 8, stations 4, config_hash 8, start 1, present n; then the
// record: stale 1, codes T, two int16 indices per slot 4 T, the cap and the price per slot 16 T,
// the table's length 2, and each event id once (LCM's string: int32 length, the bytes, a NUL).
// No string per slot.
TEST(SignalRecord, TheRecordIsCodesAndOneShortTable) {
  const pev::horizon_t h = MakeSignalledHorizon();
  const size_t T = 4, n = 3;
  const size_t before = 8 + 32 + 4 + 8 * T + 8 + 4 + 8 + 1 + n;
  const size_t record = 1 + T + 4 * T + 16 * T + 2 + (4 + std::string("cut-7").size() + 1) +
                        (4 + std::string("tariff-2").size() + 1);
  EXPECT_EQ(Encode(h).size(), before + record);
  EXPECT_EQ(Encode(MakeHorizon()).size(), before + 1 + T + 4 * T + 16 * T + 2);  // the file's: no table
}

}  // namespace
}  // namespace pevsched
