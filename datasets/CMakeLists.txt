sarbench_library(datasets
  SOURCES src/coco.cpp src/coco_io.cpp src/labels.cpp src/metrics.cpp src/voc.cpp src/yolo.cpp src/draw.cpp
          src/detector.cpp src/tools.cpp src/report.cpp
  PUBLIC_DEPS sarbench::core opencv_core nlohmann_json::nlohmann_json
  PRIVATE_DEPS pugixml::pugixml simdjson::simdjson TBB::tbb yaml-cpp
               opencv_imgproc opencv_imgcodecs opencv_objdetect opencv_dnn)
target_include_directories(sarbench_datasets SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
