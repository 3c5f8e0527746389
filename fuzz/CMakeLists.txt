# libFuzzer targets (PLANEGRIP_FUZZ=ON, clang only): the link's frame decoder, the console's
# HTTP request parser, and one binary
# per file reader from reader_fuzz.cpp. Run them with scripts/run-fuzzer.sh (make fuzz).
add_executable(frame_decoder_fuzz frame_decoder_fuzz.cpp)
target_link_libraries(frame_decoder_fuzz PRIVATE planegrip::link)
target_link_options(frame_decoder_fuzz PRIVATE -fsanitize=fuzzer)

add_executable(http_request_fuzz http_request_fuzz.cpp)
target_link_libraries(http_request_fuzz PRIVATE planegrip::net)
target_link_options(http_request_fuzz PRIVATE -fsanitize=fuzzer)

foreach(reader png pcd segcomp_range segcomp_truth scene sensor urdf planes_json runs_csv)
  add_executable(${reader}_fuzz reader_fuzz.cpp)
  target_compile_definitions(${reader}_fuzz PRIVATE PLANEGRIP_FUZZ_READER=${reader})
  target_link_libraries(${reader}_fuzz PRIVATE planegrip::simio)
  target_link_options(${reader}_fuzz PRIVATE -fsanitize=fuzzer)
  planegrip_configure_target(${reader}_fuzz)
endforeach()

# The seed corpus, written with planegrip's own writers and the shipped configuration.
add_executable(make_corpus make_corpus.cpp)
target_link_libraries(make_corpus PRIVATE planegrip::simio)
planegrip_configure_target(make_corpus)
