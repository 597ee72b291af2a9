// pipeline.hpp: a tbb::flow::graph of systems (design.md 6).  Nodes are added with their
// access lists; edges say "runs after".  check_access() refuses two nodes that may run
// concurrently and touch a field one of them writes.  run() is one try_put into the start
// node and wait_for_all(); an exception leaving a node cancels the graph, resets it and is
// rethrown.  Serial mode runs the same topology in a fixed topological order.
#pragma once

#include "engine/runtime/access.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace runtime {

class Pipeline {
public:
    using NodeId = int;

    Pipeline();
    ~Pipeline();
    Pipeline(const Pipeline&) = delete;
    Pipeline& operator=(const Pipeline&) = delete;

    NodeId add(std::string name, Access access, std::function<void()> body);

    template <class System, class Arg>
    NodeId add_system(System& system, Arg& arg)
    {
        return add(std::string(System::name), System::access(), [&system, &arg] { system(arg); });
    }

    void after(NodeId before, NodeId node);
    void after(std::initializer_list<NodeId> before, NodeId node);
    void after(NodeId before, std::initializer_list<NodeId> nodes);

    // Throws model::Error naming both systems and the field when a conflict exists.
    void check_access() const;

    void set_serial(bool serial) { serial_ = serial; }
    void run();

    std::string to_dot() const;

    // Wall seconds spent in each node since construction (or reset_timings), by node name.
    std::vector<std::pair<std::string, double>> timings() const;
    void reset_timings();
    std::size_t size() const { return nodes_.size(); }

private:
    struct Node {
        std::string name;
        Access access;
        std::function<void()> body;
        std::vector<NodeId> successors;
        std::vector<NodeId> predecessors;
        double seconds = 0;
    };
    void run_node(Node& node);
    std::vector<NodeId> topological_order() const;
    void build_graph();

    std::vector<Node> nodes_;
    bool serial_ = false;
    struct Graph;
    std::unique_ptr<Graph> graph_;
};

}  // namespace runtime
