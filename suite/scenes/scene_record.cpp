#include "suite/scenes/scene_record.h"

#include <cmath>

namespace sc::scene {

Judgement check_judgement(const SceneRun& run) {
  Judgement J;
  J.abs_floor = run.f.abs_floor;
  return J;
}

double judge_value(Judgement& J, uint64_t sample, int component, const std::vector<float>& inputs, float gpu,
                   double reference, double lo, double hi) {
  J.record_sampling_width(sample, component, inputs.data(), int(inputs.size()), gpu, reference,
                          AllowedFloats{float_down(lo), float_up(hi), false});
  return std::isnan(gpu) ? INFINITY : (gpu < lo ? lo - gpu : gpu > hi ? gpu - hi : 0);
}

void fail_property(Judgement& J, const std::string& message) {
  ++J.failed;
  if (J.findings.size() < Judgement::kKeepWorst) J.findings.push_back(message);
}

}  // namespace sc::scene
