// dcservo/scenario/log_constants.hpp — log.json: the motor's constants a lab run
// (`dcservo excite`, `dcservo rt`) writes beside its log, for `dcservo identify`
// (docs/model.md §11), which reads them back with plant_constants_from_json
// (identification.hpp). In libdcservo itself, since the real-time runner writes it.
#pragma once

#include <nlohmann/json.hpp>

namespace dcservo::io {

struct Scenario;

/// The constants `log.json` records beside a log (excite, rt), as JSON:
/// preset, the motor side's R, L, k_t, k_m, V_max, J_m, the gear keys, the
/// sensor's model, mount, counts_per_rev and counts_per_output_rev.
[[nodiscard]] nlohmann::json log_constants_json(const Scenario& sc);

}  // namespace dcservo::io
