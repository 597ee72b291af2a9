#include "engine/runtime/pipeline.hpp"

#include "engine/model/error.hpp"

#include <tbb/flow_graph.h>

#include <algorithm>
#include <chrono>
#include <sstream>

namespace runtime {

std::string_view field_name(Field f)
{
    switch (f) {
    case Field::position: return "position";
    case Field::radius: return "radius";
    case Field::velocity: return "velocity";
    case Field::cell: return "cell";
    case Field::clock: return "clock";
    case Field::pair_list: return "pair_list";
    case Field::pair_geometry: return "pair_geometry";
    case Field::pair_state: return "pair_state";
    case Field::resistance: return "resistance";
    case Field::contact_load: return "contact_load";
    case Field::repulsion_load: return "repulsion_load";
    case Field::linear_system: return "linear_system";
    case Field::stress: return "stress";
    case Field::integrator_state: return "integrator_state";
    case Field::flow: return "flow";
    case Field::neighbour_state: return "neighbour_state";
    case Field::rate: return "rate";
    case Field::stress_request: return "stress_request";
    case Field::contact_trial: return "contact_trial";
    case Field::brownian: return "brownian";
    case Field::rolling_state: return "rolling_state";
    case Field::rolling_load: return "rolling_load";
    }
    return "?";
}

struct Pipeline::Graph {
    tbb::flow::graph graph;
    tbb::flow::broadcast_node<tbb::flow::continue_msg> start{graph};
    std::vector<std::unique_ptr<tbb::flow::continue_node<tbb::flow::continue_msg>>> nodes;
};

Pipeline::Pipeline() = default;
Pipeline::~Pipeline() = default;

Pipeline::NodeId Pipeline::add(std::string name, Access access, std::function<void()> body)
{
    nodes_.push_back({std::move(name), std::move(access), std::move(body), {}, {}});
    graph_.reset();
    return static_cast<NodeId>(nodes_.size() - 1);
}

void Pipeline::after(NodeId before, NodeId node)
{
    if (before == node) throw model::Error("pipeline: a node cannot follow itself");
    nodes_.at(static_cast<std::size_t>(before)).successors.push_back(node);
    nodes_.at(static_cast<std::size_t>(node)).predecessors.push_back(before);
    graph_.reset();
}

void Pipeline::after(std::initializer_list<NodeId> before, NodeId node)
{
    for (NodeId b : before) after(b, node);
}

void Pipeline::after(NodeId before, std::initializer_list<NodeId> nodes)
{
    for (NodeId n : nodes) after(before, n);
}

std::vector<Pipeline::NodeId> Pipeline::topological_order() const
{
    std::vector<int> indegree(nodes_.size(), 0);
    for (const Node& n : nodes_)
        for (NodeId s : n.successors) ++indegree[static_cast<std::size_t>(s)];
    std::vector<NodeId> order, ready;
    for (std::size_t k = 0; k < nodes_.size(); ++k)
        if (indegree[k] == 0) ready.push_back(static_cast<NodeId>(k));
    while (!ready.empty()) {
        // Lowest id first: a fixed order for serial runs.
        std::sort(ready.begin(), ready.end(), std::greater<>());
        const NodeId k = ready.back();
        ready.pop_back();
        order.push_back(k);
        for (NodeId s : nodes_[static_cast<std::size_t>(k)].successors)
            if (--indegree[static_cast<std::size_t>(s)] == 0) ready.push_back(s);
    }
    if (order.size() != nodes_.size()) throw model::Error("pipeline: the step graph has a cycle");
    return order;
}

void Pipeline::check_access() const
{
    const std::vector<NodeId> order = topological_order();
    const std::size_t n = nodes_.size();
    // reach[a][b]: b runs after a (transitively).
    std::vector<std::vector<bool>> reach(n, std::vector<bool>(n, false));
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const auto a = static_cast<std::size_t>(*it);
        for (NodeId s : nodes_[a].successors) {
            const auto b = static_cast<std::size_t>(s);
            reach[a][b] = true;
            for (std::size_t c = 0; c < n; ++c)
                if (reach[b][c]) reach[a][c] = true;
        }
    }
    auto touches = [](const std::vector<Field>& list, Field f) {
        return std::find(list.begin(), list.end(), f) != list.end();
    };
    for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = a + 1; b < n; ++b) {
            if (reach[a][b] || reach[b][a]) continue;
            const Node& x = nodes_[a];
            const Node& y = nodes_[b];
            for (Field f : x.access.writes)
                if (touches(y.access.writes, f) || touches(y.access.reads, f))
                    throw model::Error("pipeline: systems '" + x.name + "' and '" + y.name +
                                "' may run concurrently but '" + x.name + "' writes field '" +
                                std::string(field_name(f)) + "' that the other uses");
            for (Field f : y.access.writes)
                if (touches(x.access.reads, f))
                    throw model::Error("pipeline: systems '" + y.name + "' and '" + x.name +
                                "' may run concurrently but '" + y.name + "' writes field '" +
                                std::string(field_name(f)) + "' that the other reads");
        }
}

void Pipeline::build_graph()
{
    graph_ = std::make_unique<Graph>();
    for (Node& node : nodes_) {
        Node* target = &node;
        graph_->nodes.push_back(std::make_unique<tbb::flow::continue_node<tbb::flow::continue_msg>>(
            graph_->graph, [this, target](const tbb::flow::continue_msg&) { run_node(*target); }));
    }
    for (std::size_t k = 0; k < nodes_.size(); ++k) {
        if (nodes_[k].predecessors.empty()) tbb::flow::make_edge(graph_->start, *graph_->nodes[k]);
        for (NodeId s : nodes_[k].successors)
            tbb::flow::make_edge(*graph_->nodes[k], *graph_->nodes[static_cast<std::size_t>(s)]);
    }
}

void Pipeline::run()
{
    if (serial_) {
        for (NodeId k : topological_order()) run_node(nodes_[static_cast<std::size_t>(k)]);
        return;
    }
    if (!graph_) build_graph();
    try {
        graph_->start.try_put(tbb::flow::continue_msg());
        graph_->graph.wait_for_all();
    } catch (...) {
        graph_->graph.reset();
        throw;
    }
}

void Pipeline::run_node(Node& node)
{
    const auto t0 = std::chrono::steady_clock::now();
    node.body();
    node.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<std::pair<std::string, double>> Pipeline::timings() const
{
    std::vector<std::pair<std::string, double>> out;
    for (const Node& n : nodes_) {
        auto it = std::find_if(out.begin(), out.end(), [&](const auto& e) { return e.first == n.name; });
        if (it == out.end())
            out.emplace_back(n.name, n.seconds);
        else
            it->second += n.seconds;
    }
    return out;
}

void Pipeline::reset_timings()
{
    for (Node& n : nodes_) n.seconds = 0;
}

std::string Pipeline::to_dot() const
{
    std::ostringstream out;
    out << "digraph step {\n";
    for (std::size_t k = 0; k < nodes_.size(); ++k)
        out << "  n" << k << " [label=\"" << nodes_[k].name << "\"];\n";
    for (std::size_t k = 0; k < nodes_.size(); ++k)
        for (NodeId s : nodes_[k].successors) out << "  n" << k << " -> n" << s << ";\n";
    out << "}\n";
    return out.str();
}

}  // namespace runtime
