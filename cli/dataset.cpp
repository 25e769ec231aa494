// sarbench dataset split|stats|convert: labelled image sets in any format (COCO, VOC XML, YOLO, txt).
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "common.hpp"
#include "sarbench/core/atomic_file.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/datasets/labels.hpp"
#include "sarbench/datasets/tools.hpp"
#include "sarbench/eval/provenance.hpp"

namespace sarbench::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct SourceArgs {
  std::string path, format = "auto", images, names, sizes;
  datasets::LabelSource source() const { return {path, format, images, names, false, sizes}; }
};

void add_source_options(CLI::App* cmd, SourceArgs& s) {
  cmd->add_option(
         "--labels,--gt", s.path,
         "Labels: a COCO json, or a folder of VOC XML, YOLO txt or 'class left top width height' txt")
      ->required();
  cmd->add_option("--format", s.format, "auto, coco, voc-xml, yolo, txt (auto: as detect-eval --gt-format)")
      ->capture_default_str()
      ->check(CLI::IsMember(datasets::label_formats()));
  cmd->add_option("--images", s.images, "Images folder (YOLO sizes; images without labels join the set)");
  cmd->add_option("--names", s.names, "Class names: one per line, or a YOLO data.yaml");
  cmd->add_option("--sizes", s.sizes,
                  "YOLO: image size list ('stem width height' lines) instead of the images");
}

void log_load(const SourceArgs& s, const datasets::LabelSet& l) {
  if (l.images_without_labels)
    spdlog::info("{}: {} images have no label file (images without objects)", s.path,
                 l.images_without_labels);
  if (l.labels_without_image)
    spdlog::warn("{}: {} label files have no image in {}", s.path, l.labels_without_image, l.images_dir);
}

struct SplitArgs {
  SourceArgs src;
  std::vector<double> ratios = {0.7, 0.2, 0.1};
  std::vector<std::string> names;
  std::uint64_t seed = 1;
  std::string out;
};

void run_split(const SplitArgs& a) {
  check_outputs({}, {a.out});
  const datasets::LabelSet l = datasets::load_label_set(a.src.source());
  log_load(a.src, l);
  const std::vector<datasets::Split> splits = datasets::split_images(l.gt, a.ratios, a.seed, a.names);
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (!fs::is_directory(a.out)) throw InputError(a.out, "cannot create the output folder");
  json summary = json::array();
  std::ostringstream os;
  // Lines are image paths in the images folder used (given, or found beside YOLO labels); bare file names
  // only when no folder is known (a COCO file's file_name).
  const std::string images = a.src.images.empty() ? l.images_dir : a.src.images;
  for (const auto& s : splits) {
    std::string lines;
    for (const std::int64_t id : s.images) {
      const std::string f = l.gt.image_files.count(id) ? l.gt.image_files.at(id) : std::to_string(id);
      lines += (images.empty() ? fs::path(f) : fs::path(images) / fs::path(f).filename()).string() + "\n";
    }
    const std::string file = (fs::path(a.out) / (s.name + ".txt")).string();
    write_file_atomic(file, lines);
    summary.push_back({{"name", s.name},
                       {"file", file},
                       {"images", s.images.size()},
                       {"with_objects", s.with_objects},
                       {"without_objects", s.without_objects}});
    os << " " << s.name << ": " << s.images.size() << " images (" << s.with_objects << " with objects, "
       << s.without_objects << " without) -> " << file << "\n";
  }
  const json report = {{"schema_version", 1},
                       {"kind", "dataset_split"},
                       {"provenance", eval::provenance(process_argv())},
                       {"labels",
                        {{"source", a.src.path},
                         {"format", l.format},
                         {"images", l.gt.image_ids.size()},
                         {"images_dir", images}}},
                       {"ratios", a.ratios},
                       {"seed", a.seed},
                       {"stratified_by", "whether an image has objects"},
                       {"splits", summary}};
  write_json((fs::path(a.out) / "split.json").string(), report);
  std::cout << os.str();
}

struct StatsArgs {
  SourceArgs src;
  std::string output;
};

void run_stats(const StatsArgs& a) {
  const datasets::LabelSet l = datasets::load_label_set(a.src.source());
  log_load(a.src, l);
  const datasets::DatasetStats s = datasets::dataset_stats(l.gt);
  json classes = json::array();
  for (const auto& c : s.classes)
    classes.push_back({{"category_id", c.category_id},
                       {"name", c.name},
                       {"boxes", c.boxes},
                       {"images", c.images},
                       {"small", c.small}});
  json hist = json::array();
  for (std::size_t b = 0; b < s.size_counts.size(); ++b)
    hist.push_back(
        {{"min_side_px", s.size_edges[b]},
         {"max_side_px", std::isinf(s.size_edges[b + 1]) ? json(nullptr) : json(s.size_edges[b + 1])},
         {"boxes", s.size_counts[b]}});
  json sizes = json::array();
  for (const auto& [wh, n] : s.image_sizes)
    sizes.push_back({{"width", wh[0]}, {"height", wh[1]}, {"images", n}});
  const double n = static_cast<double>(std::max<std::int64_t>(1, s.annotations));
  const json report = {{"schema_version", 1},
                       {"kind", "dataset_stats"},
                       {"provenance", eval::provenance(process_argv())},
                       {"labels", {{"source", a.src.path}, {"format", l.format}}},
                       {"images", s.images},
                       {"images_without_objects", s.images_without_objects},
                       {"annotations", s.annotations},
                       {"crowd", s.crowd},
                       {"difficult", s.difficult},
                       {"coco_area_classes",
                        {{"small", s.small},
                         {"medium", s.medium},
                         {"large", s.large},
                         {"share_small", s.annotations ? static_cast<double>(s.small) / n : 0.0},
                         {"rule", "box area w*h: small < 32^2 <= medium < 96^2 <= large"}}},
                       {"median_box_side_px", s.median_box_side},
                       {"median_relative_box_side", s.median_relative_side},
                       {"box_side_histogram", {{"side", "sqrt(w*h) in pixels"}, {"bins", hist}}},
                       {"image_sizes", sizes},
                       {"classes", classes}};
  std::ostringstream os;
  os << " " << s.images << " images (" << s.images_without_objects << " without objects), " << s.annotations
     << " boxes";
  if (s.crowd) os << " (" << s.crowd << " crowd)";
  if (s.difficult) os << " (" << s.difficult << " difficult)";
  os << "\n small / medium / large (COCO areas): " << s.small << " / " << s.medium << " / " << s.large
     << "  (" << std::fixed << std::setprecision(1) << 100.0 * static_cast<double>(s.small) / n
     << " % small); median box side " << s.median_box_side << " px\n box side histogram (px):";
  for (std::size_t b = 0; b < s.size_counts.size(); ++b)
    os << " [" << s.size_edges[b]
       << (std::isinf(s.size_edges[b + 1]) ? "+"
                                           : "-" + std::to_string(static_cast<int>(s.size_edges[b + 1])))
       << "): " << s.size_counts[b];
  os << "\n";
  std::vector<datasets::ClassStats> top = s.classes;
  std::stable_sort(top.begin(), top.end(), [](const auto& x, const auto& y) { return x.boxes > y.boxes; });
  os << " classes by boxes:";
  for (std::size_t i = 0; i < std::min<std::size_t>(10, top.size()); ++i)
    os << " " << top[i].name << " " << top[i].boxes << " (" << top[i].images << " images)"
       << (i + 1 < std::min<std::size_t>(10, top.size()) ? "," : "");
  os << "\n";
  emit_report(a.output, report, os.str());
}

struct ConvertArgs {
  SourceArgs src;
  std::string to, out;
};

void run_convert(const ConvertArgs& a) {
  if (a.to == "coco")
    check_outputs({a.out});  // one JSON file
  else
    check_outputs({}, {a.out});  // a folder of label files
  const datasets::LabelSet l = datasets::load_label_set(a.src.source());
  log_load(a.src, l);
  const datasets::WriteReport r = datasets::write_label_set(l.gt, a.to, a.out);
  if (r.dropped_crowd)
    spdlog::warn("{}: {} crowd annotations left out ({} has no crowd regions)", a.out, r.dropped_crowd, a.to);
  if (r.lost_difficult_flags)
    spdlog::warn("{}: {} difficult boxes written as ordinary boxes (YOLO has no difficult flag)", a.out,
                 r.lost_difficult_flags);
  std::cout << " " << l.format << " -> " << a.to << ": " << r.images << " images, " << r.boxes << " boxes, "
            << l.gt.category_ids.size() << " classes -> " << a.out << "\n";
}

}  // namespace

void register_dataset_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("dataset", "Labelled image sets: split, statistics, format conversion");
  cmd->require_subcommand(1);

  auto sp = std::make_shared<SplitArgs>();
  CLI::App* split = cmd->add_subcommand(
      "split",
      "Deterministic split stratified by whether an image has objects; writes one image list per split");
  add_source_options(split, sp->src);
  split->add_option("--ratios", sp->ratios, "Split ratios, summing to 1 (the paper: 700/200/100 of 1000)")
      ->delimiter(',')
      ->capture_default_str();
  split->add_option("--split-names", sp->names, "Names of the splits (default train,val,test)")
      ->delimiter(',');
  split->add_option("--seed", sp->seed, "Seed of the shuffle")->capture_default_str();
  split->add_option("-o,--output", sp->out, "Output folder: <name>.txt image lists and split.json")
      ->required();
  split->callback([sp] { run_split(*sp); });

  auto st = std::make_shared<StatsArgs>();
  CLI::App* stats = cmd->add_subcommand(
      "stats", "Per-class counts, box-size histogram and share of small boxes, images without objects");
  add_source_options(stats, st->src);
  stats->add_option("-o,--output", st->output,
                    "Write the JSON here (atomically); the summary then goes to stdout");
  stats->callback([st] { run_stats(*st); });

  auto cv = std::make_shared<ConvertArgs>();
  CLI::App* convert =
      cmd->add_subcommand("convert", "Convert labels between COCO json, Pascal VOC XML and YOLO txt");
  add_source_options(convert, cv->src);
  convert->add_option("--to", cv->to, "coco (a json file), voc-xml or yolo (a folder, with classes.txt)")
      ->required()
      ->check(CLI::IsMember({"coco", "voc-xml", "yolo"}));
  convert
      ->add_option("-o,--output", cv->out,
                   "Output file (coco) or new folder (voc-xml, yolo); written atomically")
      ->required();
  convert->callback([cv] { run_convert(*cv); });
}

}  // namespace sarbench::cli
