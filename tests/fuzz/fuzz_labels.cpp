// Detection labels and results: COCO ground truth and results, VOC XML, YOLO and Ultralytics txt, data.yaml.
#include "fuzz_support.hpp"
#include "sarbench/datasets/coco.hpp"
#include "sarbench/datasets/voc.hpp"
#include "sarbench/datasets/yolo.hpp"

namespace {

// The ground truth results are read against: two images, two categories.
const sarbench::datasets::CocoGroundTruth& ground_truth() {
  static const sarbench::datasets::CocoGroundTruth gt = [] {
    sarbench::datasets::CocoGroundTruth g;
    g.image_ids = {1, 2};
    g.image_files = {{1, "a.jpg"}, {2, "b.jpg"}};
    g.image_sizes = {{1, {640, 480}}, {2, {100, 100}}};
    g.category_ids = {1, 2};
    g.category_names = {{1, "person"}, {2, "car"}};
    return g;
  }();
  return gt;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace ds = sarbench::datasets;
  const std::string what = FUZZ_WHAT;
  return sarbench::fuzz::run([&] {
    if (what == "coco_gt") {
      (void)ds::load_coco_ground_truth(sarbench::fuzz::write_input(data, size, "gt.json"));
    } else if (what == "coco_results") {
      ds::ResultsReport rep;
      (void)ds::load_coco_results(sarbench::fuzz::write_input(data, size, "results.json"), ground_truth(),
                                  rep);
    } else if (what == "voc_xml") {
      const std::string f = sarbench::fuzz::write_input(data, size, "voc/a.xml");
      (void)ds::load_voc_xml(std::filesystem::path(f).parent_path().string());
    } else if (what == "data_yaml") {
      (void)ds::load_data_yaml_names(sarbench::fuzz::write_input(data, size, "data.yaml"));
    } else {  // yolo (labels) or ultralytics (results with the confidence last), sizes known by stem
      const std::string f = sarbench::fuzz::write_input(data, size, "labels/a.txt");
      ds::YoloReadOptions o;
      o.columns = what == "yolo" ? ds::YoloColumns::label : ds::YoloColumns::confidence_last;
      o.size_of = [](const std::string&) { return std::optional<std::pair<int, int>>({640, 480}); };
      (void)ds::load_yolo_boxes(std::filesystem::path(f).parent_path().string(), "", {"person", "car"}, o);
    }
  });
}
