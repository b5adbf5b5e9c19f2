// The kinematic model's log density and gradient in one pass over the time
// steps, for the sampler. The generic path (ModelProgram::CostAndGradient)
// calls each term's Ceres cost function and scatters its Jacobian; here the
// observation, vertical-rate and smoothness terms are written out (they are
// affine, their derivatives are constants) and the Delta C_D term is
// differentiated with Jets over the 8 quantities it depends on (C_D0, e, mass,
// h, V, VS, a and the thrust level when it is sampled; width 8, whole SIMD
// registers) through
// the same KinematicDragResidual::Residual the Ceres cost uses. A model with
// candidate effects (ModelOptions::effects) differentiates its Delta C_D
// terms through KinematicEffectDragResidual with Jets of width 16 (the 7
// quantities and up to kMaxEffectSlots effect parameters). Priors and
// anything else go through the generic path. Tests check the result against
// ModelProgram::CostAndGradient.
//
//   auto fused = model::KinematicFusedGradient::Create(model);  // null if not applicable
//   double cost; fused->CostAndGradient(x, &cost, grad);
#pragma once

#include <memory>
#include <vector>

#include "ste/model/ste_model.h"

namespace ste::model {

class KinematicFusedGradient {
 public:
  // Null unless `model` is the kinematic model with one mass per flight, and
  // its effects leave the speed observation alone (a wind replaces it) and
  // read at most kMaxEffectSlots parameters per step: the others take the
  // generic path. Keeps a reference to `model`.
  static std::unique_ptr<KinematicFusedGradient> Create(const SteModel& model);

  // 0.5 sum r^2 and its gradient (grad: num_parameters() entries, or null for
  // the cost alone). False where the model cannot be evaluated.
  bool CostAndGradient(const double* x, double* cost, double* grad) const;

  // Threads for one evaluation (OpenMP over blocks of flights; 1 = serial, the
  // default). The result does not depend on it. Not to be changed while another
  // thread evaluates.
  void SetThreads(int threads) { threads_ = threads < 1 ? 1 : threads; }
  static constexpr int kChunkSteps = 2048;
  static constexpr int kMaxEffectSlots = 9;  // 7 + 9 = 16, the Jet width of an effect step

 private:
  struct Step {
    int state = 0;                 // offset of {h, V} at this step
    double h_obs = 0, v_obs = 0;   // observation means
    double vs_obs = 0;             // observed vertical rate (has_vs)
    bool has_vs = false, has_drag = false;
    bool interior = false;         // smoothness and the vertical rate (a drag term only if not energy-excluded)
    int drag = -1;                 // index into drag_ (interior steps)
    int effect_drag = -1;          // index into effect_drag_ (interior steps of an effect model)
  };
  // Where an effect step's slot sits in x, and where its gradient goes.
  struct EffectSlot {
    int offset = 0;
    int shared = -1;  // index into ChunkSums::g_effects; -1: a block of the flight's own (in place)
  };
  struct Flight {
    int mass = 0;  // offset of the flight's mass
    int level = -1;     // offset of its sampled thrust level (climb or idle), -1: held fixed
    int level_sum = 2;  // its slot in ChunkSums::g_polar: 2 the climb's level, 3 the idle level
    double inv_2dt = 0, w_h = 0, w_v = 0;
    std::vector<Step> steps;
  };
  struct Chunk {
    int first = 0, last = 0;  // flights [first, last)
  };
  struct ChunkSums {
    double sum = 0.0, g_polar[4] = {0.0, 0.0, 0.0, 0.0};  // C_D0, e, thrust level, idle thrust level
    std::vector<double> g_effects;                    // the shared effect parameters (effect_shared_)
    bool ok = true;
  };
  explicit KinematicFusedGradient(const SteModel& model) : model_(model) {}
  bool AccumulateChunk(const double* x, const Chunk& c, ChunkSums* sums, double* grad) const;
  // The Delta C_D of an effect step and its gradient; false where it cannot be evaluated.
  bool AccumulateEffectStep(const double* x, int index, double cd0, double e, double mass, double h, double v,
                            double vs, double accel, ChunkSums* sums, double* r, double* g_base, double* grad) const;

  const SteModel& model_;
  int cd0_ = 0;     // offset of {cd0, e}
  int level_ = -1;       // offset of the sampled thrust level, -1: none
  int idle_level_ = -1;  // offset of the sampled idle thrust level, -1: none
  double inv_sigma_h_ = 0, inv_sigma_v_ = 0, inv_sigma_vs_ = 0;
  std::vector<Flight> flights_;
  std::vector<KinematicDragResidual> drag_;
  std::vector<KinematicEffectDragResidual> effect_drag_;
  std::vector<std::vector<EffectSlot>> effect_slots_;  // per effect step
  std::vector<int> effect_shared_;                     // offsets of the shared effect parameters
  std::vector<int> other_terms_;  // evaluated by the program
  std::vector<Chunk> chunks_;
  int threads_ = 1;
};

}  // namespace ste::model
