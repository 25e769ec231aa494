sarbench_library(datasets
  SOURCES src/coco.cpp src/coco_io.cpp src/voc.cpp src/yolo.cpp
  PUBLIC_DEPS sarbench::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json pugixml::pugixml simdjson::simdjson TBB::tbb)
