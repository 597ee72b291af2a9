// suspflow-shear: simple shear under Lees-Edwards boundaries.
#include "apps/run_app.hpp"

int main(int argc, char** argv)
{
    return apps::run_flow_app(model::FlowType::shear, "suspflow-shear", argc, argv);
}
