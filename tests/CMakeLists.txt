# Integration tests: real ikd servers on ephemeral loopback ports, real HTTP
# scrapes, real client processes.
add_library(ik_test_support process_util.cc)
target_link_libraries(ik_test_support PUBLIC Threads::Threads)

# --- service (server/) tests -------------------------------------------------
# --- client (client/) tests --------------------------------------------------
# --- verification (verify/) tests --------------------------------------------
