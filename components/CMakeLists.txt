# What every process shares, one folder per library, bottom first: each folder includes only the
# folders listed before it (tests/layering), and no folder of components/ includes any other folder
# of the tree.
#   measures/   foresight_measures   the measures of a run and the series they are computed from
#   core/       foresight_core       pure pieces (no DDS): the configuration engine, Cyclone XML, data
#                                    paths, progress, real-time settings of a process
#   framework/  foresight_component  the component framework: ports, step engine, plant seam,
#                                    in-memory transport (no DDS calls)
#   security/   foresight_security   DDS Security: authority, identities, governance, permissions
#   dds/        foresight_dds        the layer over Cyclone, the component runtime and the drivers
#   launcher/   foresight_launcher   the launcher: components as separate processes
add_subdirectory(measures)
add_subdirectory(core)
add_subdirectory(framework)
add_subdirectory(security)
add_subdirectory(dds)
add_subdirectory(launcher)
