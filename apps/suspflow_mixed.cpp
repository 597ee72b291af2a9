// suspflow-mixed: mixed planar flows, 0 <= beta3 < 1, in the generalised Kraynik-Reinelt cell.
#include "apps/run_app.hpp"

int main(int argc, char** argv)
{
    return apps::run_flow_app(model::FlowType::mixed, "suspflow-mixed", argc, argv);
}
