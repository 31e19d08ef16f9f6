// avsa vision IMAGE [--dump DIR] [--json OUT.json]; avsa vision --stereo LEFT RIGHT; avsa shape
#include <memory>
#include <string>

#include "avsa/common/error.hpp"
#include "avsa/experiment/image_analysis.hpp"
#include "commands.hpp"

namespace avsa::tools {

void addVisionCommand(CLI::App& app) {
  auto o = std::make_shared<experiment::ImageAnalysisOptions>();
  CLI::App* cmd =
      app.add_subcommand("vision", "Run the cortical cell model on an image: edges, corners");
  auto* image = cmd->add_option("IMAGE", o->image, "Input image (PNG, JPEG, ...)");
  cmd->add_option("--dump", o->dump,
                  "Write C_avg, E_avg, per-scale maps and the corner overlay here");
  cmd->add_option("--json", o->json, "Write the corners as JSON");
  cmd->add_flag("--grey", o->grey_only, "Grey channel only (no colour opponency)");
  cmd->add_option("--models", o->models, "Directory of object model files (*.yaml) to match");
  auto* stereo = cmd->add_option("--stereo", o->stereo,
                                 "A stereo pair LEFT RIGHT instead of IMAGE: clusters, stereo "
                                 "pairing, depth (Sect. 6.5)")
                     ->expected(2)
                     ->excludes(image);
  cmd->add_option("--cameras", o->cameras,
                  "With --stereo: the cameras' intrinsics and poses (avsa render --info FILE)")
      ->needs(stereo);
  cmd->callback([o] {
    if (!o->stereo.empty()) {
      experiment::analyseStereoPair(*o);
    } else if (o->image.empty()) {
      throw Error("avsa vision: give an IMAGE or --stereo LEFT RIGHT");
    } else {
      experiment::analyseImage(*o);
    }
  });
}

void addShapeCommand(CLI::App& app) {
  CLI::App* shape = app.add_subcommand("shape", "Object models (model graphs)");
  shape->require_subcommand(1);
  struct LearnOptions {
    std::string image;
    std::string name;
    std::string out;
  };
  auto o = std::make_shared<LearnOptions>();
  CLI::App* learn = shape->add_subcommand("learn", "Extract a model graph from a clean image");
  learn->add_option("IMAGE", o->image, "A clean image of the object")->required();
  learn->add_option("--name", o->name, "The object's name")->required();
  learn->add_option("--out", o->out, "Model file to write (default NAME.yaml)");
  learn->callback([o] { experiment::learnShape(o->image, o->name, o->out); });
}

}  // namespace avsa::tools
