add_executable(s2g main.cc scan_commands.cc model_commands.cc supervise_commands.cc grasp_commands.cc run_commands.cc bench_commands.cc sweep_bench.cc model_scale_bench.cc)
target_link_libraries(s2g PRIVATE s2g::core s2g::scenes s2g::sim s2g::modeling s2g::grasp s2g::eval s2g::reports s2g::benchlib CLI11::CLI11 TBB::tbb nlohmann_json::nlohmann_json)
# The supervisor's web view (s2g supervise SCAN --serve): its HTTP server and page.
target_sources(s2g PRIVATE web_view.cc web_view_page.cc http_server.cc)
set_target_properties(s2g PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
s2g_warnings(s2g)
