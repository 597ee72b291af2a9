// runtime::Pipeline: edges order the nodes, independent nodes may run side by side, access
// conflicts between nodes that may run concurrently are refused with both names and the
// field, exceptions come out of run() and the graph can run again, serial mode gives a
// fixed topological order.
#include "engine/model/error.hpp"
#include "engine/runtime/pipeline.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using runtime::Access;
using runtime::Field;
using runtime::Pipeline;

TEST(Pipeline, RunsEveryNodeOnceAfterItsPredecessors)
{
    Pipeline p;
    std::mutex m;
    std::vector<std::string> order;
    auto log = [&](std::string s) { return [&, s] { std::lock_guard<std::mutex> l(m); order.push_back(s); }; };
    const auto a = p.add("a", {{}, {Field::position}}, log("a"));
    const auto b = p.add("b", {{Field::position}, {Field::resistance}}, log("b"));
    const auto c = p.add("c", {{Field::position}, {Field::contact_load}}, log("c"));
    const auto d = p.add("d", {{Field::resistance, Field::contact_load}, {Field::linear_system}}, log("d"));
    p.after(a, {b, c});
    p.after({b, c}, d);
    p.check_access();
    for (int k = 0; k < 3; ++k) {
        order.clear();
        p.run();
        ASSERT_EQ(order.size(), 4u);
        EXPECT_EQ(order.front(), "a");
        EXPECT_EQ(order.back(), "d");
    }
}

TEST(Pipeline, RefusesTwoConcurrentNodesThatWriteTheSameField)
{
    Pipeline p;
    const auto a = p.add("start", {{}, {}}, [] {});
    const auto b = p.add("lubrication", {{Field::pair_geometry}, {Field::linear_system}}, [] {});
    const auto c = p.add("contacts", {{Field::pair_geometry}, {Field::linear_system}}, [] {});
    p.after(a, {b, c});
    try {
        p.check_access();
        FAIL() << "conflict not detected";
    } catch (const model::Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("lubrication"), std::string::npos) << msg;
        EXPECT_NE(msg.find("contacts"), std::string::npos) << msg;
        EXPECT_NE(msg.find("linear_system"), std::string::npos) << msg;
    }
}

TEST(Pipeline, RefusesAConcurrentWriterOfAFieldAnotherNodeReads)
{
    Pipeline p;
    const auto b = p.add("stress", {{Field::pair_geometry}, {Field::stress}}, [] {});
    const auto c = p.add("pair_update", {{}, {Field::pair_geometry}}, [] {});
    (void)b;
    (void)c;
    EXPECT_THROW(p.check_access(), model::Error);
}

TEST(Pipeline, AcceptsConflictingNodesWhenAnEdgeOrdersThem)
{
    Pipeline p;
    const auto a = p.add("first", {{}, {Field::linear_system}}, [] {});
    const auto m = p.add("middle", {{}, {}}, [] {});
    const auto b = p.add("second", {{Field::linear_system}, {Field::linear_system}}, [] {});
    p.after(a, m);
    p.after(m, b);   // ordered transitively
    EXPECT_NO_THROW(p.check_access());
}

TEST(Pipeline, PropagatesAnExceptionFromANodeAndCanRunAgain)
{
    Pipeline p;
    std::atomic<int> calls{0};
    bool fail = true;
    const auto a = p.add("a", {{}, {}}, [&] {
        ++calls;
        if (fail) throw model::Error("boom");
    });
    const auto b = p.add("b", {{}, {}}, [&] { ++calls; });
    p.after(a, b);
    EXPECT_THROW(p.run(), model::Error);
    fail = false;
    calls = 0;
    p.run();
    EXPECT_EQ(calls.load(), 2);
}

TEST(Pipeline, SerialModeRunsAFixedTopologicalOrder)
{
    Pipeline p;
    std::vector<int> order;
    const auto a = p.add("a", {{}, {}}, [&] { order.push_back(0); });
    const auto b = p.add("b", {{}, {}}, [&] { order.push_back(1); });
    const auto c = p.add("c", {{}, {}}, [&] { order.push_back(2); });
    p.after(b, a);   // b before a; c independent
    p.set_serial(true);
    p.run();
    EXPECT_EQ(order, (std::vector<int>{1, 0, 2}));
    (void)c;
}

TEST(Pipeline, RefusesACycle)
{
    Pipeline p;
    const auto a = p.add("a", {{}, {}}, [] {});
    const auto b = p.add("b", {{}, {}}, [] {});
    p.after(a, b);
    p.after(b, a);
    EXPECT_THROW(p.check_access(), model::Error);
}

TEST(Pipeline, PrintsItsScheduleAsGraphviz)
{
    Pipeline p;
    const auto a = p.add("neighbours", {{}, {}}, [] {});
    const auto b = p.add("geometry", {{}, {}}, [] {});
    p.after(a, b);
    const std::string dot = p.to_dot();
    EXPECT_NE(dot.find("neighbours"), std::string::npos);
    EXPECT_NE(dot.find("n0 -> n1"), std::string::npos);
}

}  // namespace
