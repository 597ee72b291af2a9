// suspflow-shear: simple shear under Lees-Edwards boundaries.
#include "apps/run_app.hpp"

int main(int argc, char** argv)
{
    return apps::run_flow_app(engine::FlowType::shear, "suspflow-shear", argc, argv);
}
