# ffvo_pipeline: frames -> chunks -> poses and map behind one object (ffvo::Pipeline), between
# the libraries (model, postopt, map) and the front ends (the ffvo CLI, the Python bindings, a
# vehicle integrator's program). Frame sources read image folders, KITTI / TUM sequences and
# (through OpenCV) video files. Full build only: the back end needs Ceres, the map Open3D.
add_library(ffvo_pipeline src/pipeline.cpp src/chunk_record.cpp src/backend.cpp
            src/frame_source.cpp src/video_source_opencv.cpp)
target_include_directories(ffvo_pipeline PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffvo_pipeline PUBLIC ffvo_model ffvo_postopt ffvo_map ffvo_runtime Eigen3::Eigen
                      Threads::Threads PRIVATE ${OpenCV_LIBS})
