// suspflow-extension: planar extension under Kraynik-Reinelt boundaries.
#include "apps/run_app.hpp"

int main(int argc, char** argv)
{
    return apps::run_flow_app(model::FlowType::extension, "suspflow-extension", argc, argv);
}
