# One target per folder; edges point one way:
#   diag <- model <- modal <- axes, response <- analysis <- sampling
#   exec (the threads of a run) <- io, generate, screen
#   dist (the ranks of a run: Reducer; MPI only in screen-mpi) <- generate, screen
#   diag <- io (dataset I/O: knows nothing of physics or rules)
#   screen <- discover (rank, suggest) <- report (HTML)
#   cli uses them all
add_subdirectory(diag)
add_subdirectory(exec)
add_subdirectory(dist)
add_subdirectory(model)
add_subdirectory(modal)
add_subdirectory(axes)
add_subdirectory(response)
add_subdirectory(analysis)
add_subdirectory(sampling)
add_subdirectory(io)
add_subdirectory(generate)
add_subdirectory(expr)
add_subdirectory(screen)
add_subdirectory(discover)
add_subdirectory(report)
add_subdirectory(cli)
