# umv_model: the UMV robot on the engine. Knows nothing of RL.
add_library(umv_model STATIC src/params.cc src/umv.cc src/scripted.cc)
target_include_directories(umv_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(umv_model PUBLIC umv_engine umv_common)
umv_set_warnings(umv_model)
