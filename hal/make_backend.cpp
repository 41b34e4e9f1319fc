#include "hal/make_backend.hpp"

#include "hal/comedi_backend.hpp"
#include "hal/sim_backend.hpp"

namespace shake::hal {

std::unique_ptr<Backend> make_backend(const config::RigConfig& rig) {
  switch (rig.backend.kind) {
    case config::BackendKind::Sim:
      return std::make_unique<SimBackend>();
    case config::BackendKind::Comedi:
      return std::make_unique<ComediBackend>();
  }
  return std::make_unique<SimBackend>();
}

}  // namespace shake::hal
