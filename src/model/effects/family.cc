#include "ste/model/effect.h"

namespace ste::model {

const ConfoundedFamily kThrustAndMassFamily = {
    "thrust and mass",
    "a known mass (a mass column), fuel flow, airspeed with a temperature column, or the idle descent of the same "
    "flights"};

}  // namespace ste::model
