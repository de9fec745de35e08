// The board's session (src/rt/board_session.hpp, docs/hardware.md "Sessions"):
// bound to the first hello's id and sender; a repeated hello answered again;
// a stranger's hello, datagrams of other sessions or senders refused and
// counted; a new hello binds only after the peer was silent for
// max(50 ms, 25·Ts). Time is passed in: no clock.
#include <gtest/gtest.h>

#include "rt/board_session.hpp"

namespace {

using namespace dcservo::rt;

Message msg(MessageType type, std::uint64_t session) {
  Message m;
  m.type = type;
  m.session_id = session;
  return m;
}

constexpr std::int64_t ms = 1'000'000;

TEST(BoardSession, GoneAfterIsFiftyMillisecondsOrTwentyFivePeriods) {
  EXPECT_EQ(session_gone_after_ns(1 * ms), 50 * ms);
  EXPECT_EQ(session_gone_after_ns(2 * ms), 50 * ms);
  EXPECT_EQ(session_gone_after_ns(4 * ms), 100 * ms);
}

TEST(BoardSession, BindsToTheFirstHelloAndObeysOnlyIt) {
  BoardSession s(session_gone_after_ns(ms));
  const std::uint64_t host = 1, stranger = 2;
  EXPECT_EQ(s.admit(msg(MessageType::voltage, 7), host, 0), Admission::reject);  // nothing bound yet
  EXPECT_EQ(s.admit(msg(MessageType::hello, 7), host, 0), Admission::bind);
  EXPECT_EQ(s.admit(msg(MessageType::hello, 7), host, 1 * ms), Admission::repeat_hello);
  EXPECT_EQ(s.admit(msg(MessageType::sample_request, 7), host, 2 * ms), Admission::accept);
  EXPECT_EQ(s.admit(msg(MessageType::voltage, 7), host, 2 * ms), Admission::accept);
  // A stranger: another session id, the session's id from another sender, another hello.
  EXPECT_EQ(s.admit(msg(MessageType::voltage, 8), host, 3 * ms), Admission::reject);
  EXPECT_EQ(s.admit(msg(MessageType::voltage, 7), stranger, 3 * ms), Admission::reject);
  EXPECT_EQ(s.admit(msg(MessageType::hello, 9), stranger, 3 * ms), Admission::reject);
  EXPECT_EQ(s.admit(msg(MessageType::hello, 7), stranger, 3 * ms), Admission::reject);
  EXPECT_EQ(s.admit(msg(MessageType::hello, 9), host, 3 * ms), Admission::reject);
  EXPECT_EQ(s.admit(msg(MessageType::bye, 8), host, 3 * ms), Admission::reject);
  EXPECT_TRUE(s.bound());
  EXPECT_EQ(s.session_id(), 7u);
  EXPECT_EQ(s.peer(), host);
  EXPECT_EQ(s.counters().wrong_session, 3u);  // incl. the voltage before the hello
  EXPECT_EQ(s.counters().wrong_peer, 1u);
  EXPECT_EQ(s.counters().refused_hellos, 3u);
  EXPECT_EQ(s.rejected(), 7u);
}

TEST(BoardSession, AStrangersHelloBindsOnlyOnceThePeerIsGone) {
  BoardSession s(session_gone_after_ns(ms));
  EXPECT_EQ(s.admit(msg(MessageType::hello, 7), 1, 0), Admission::bind);
  EXPECT_EQ(s.admit(msg(MessageType::voltage, 7), 1, 10 * ms), Admission::accept);
  // Stranger hellos while the peer is alive, even long after the hello: refused.
  EXPECT_EQ(s.admit(msg(MessageType::hello, 9), 2, 60 * ms), Admission::reject);
  EXPECT_EQ(s.admit(msg(MessageType::hello, 9), 2, 10 * ms + 50 * ms), Admission::reject);  // exactly 50 ms
  // Stranger datagrams do not keep the session alive; only the peer's do.
  EXPECT_EQ(s.admit(msg(MessageType::hello, 9), 2, 10 * ms + 50 * ms + 1), Admission::bind);
  EXPECT_EQ(s.session_id(), 9u);
  EXPECT_EQ(s.peer(), 2u);
  EXPECT_EQ(s.admit(msg(MessageType::voltage, 7), 1, 61 * ms), Admission::reject);  // the old session is over
  EXPECT_EQ(s.admit(msg(MessageType::voltage, 9), 2, 61 * ms), Admission::accept);
}

TEST(BoardSession, ByeEndsTheSessionAndZeroIsNoSession) {
  BoardSession s(session_gone_after_ns(ms));
  EXPECT_EQ(s.admit(msg(MessageType::hello, 0), 1, 0), Admission::reject);
  EXPECT_FALSE(s.bound());
  EXPECT_EQ(s.admit(msg(MessageType::hello, 5), 1, 0), Admission::bind);
  EXPECT_EQ(s.admit(msg(MessageType::bye, 5), 1, 1 * ms), Admission::accept);
  EXPECT_FALSE(s.bound());
  EXPECT_EQ(s.admit(msg(MessageType::voltage, 5), 1, 2 * ms), Admission::reject);
  EXPECT_EQ(s.admit(msg(MessageType::hello, 6), 3, 2 * ms), Admission::bind);  // at once after a bye
}

}  // namespace
