# engine/: everything between the components and the apps, as one library per layer
# (design.md 2).  The links are the layering: each library links only the ones below it.
#   model       components                     the laws, units, cell geometry
#   runtime     model                          the pipeline kernel: flow graph, access, parallel, signals
#   (systems/)  model, runtime                 the step's systems (their own folder)
#   io          model                          what a run reads and writes
#   packing     io                             random packings of a scene's generator
#   simulation  systems, io, packing, runtime  a scene into a World, a program and a run
add_subdirectory(model)
add_subdirectory(runtime)
add_subdirectory(io)
add_subdirectory(packing)
add_subdirectory(simulation)
