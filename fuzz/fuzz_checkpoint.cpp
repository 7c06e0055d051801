// libFuzzer target: the checkpoint reader, formats 1 to 4 (see round_trip.hpp).
#include "round_trip.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using lubdyn::io::CheckpointRecord;
    using lubdyn::io::ClockRecord;
    return fuzz::round_trip(
        data, size, [](std::istream& in, const std::string& source) { return lubdyn::io::parse_checkpoint(in, source); },
        [](std::ostream& out, const CheckpointRecord& r) { lubdyn::io::write_checkpoint(out, r); },
        [](const CheckpointRecord& again, const CheckpointRecord& first) {
            // Formats 1 to 3 are written as format 4, format 1 with a zero clock, before 4 with the
            // configuration's strain as the accumulated one.
            const ClockRecord c = first.clock.value_or(ClockRecord{}), w = again.clock.value();
            bool same = again.config.particles.position == first.config.particles.position &&
                        again.config.strain == first.config.strain && again.contacts.size() == first.contacts.size() &&
                        again.parameters == first.parameters && w.time == c.time && w.steps == c.steps &&
                        w.last_dt == c.last_dt && w.solved_dt == c.solved_dt && w.offset == c.offset &&
                        w.accumulated_strain == c.accumulated_strain.value_or(first.config.strain) &&
                        w.direction == c.direction &&
                        again.series.size() == first.series.size();
            for (std::size_t k = 0; same && k < again.series.size(); ++k) {
                same = again.series[k].name == first.series[k].name && again.series[k].values == first.series[k].values;
            }
            for (std::size_t k = 0; same && k < again.contacts.size(); ++k) {
                same = again.contacts[k].i == first.contacts[k].i && again.contacts[k].j == first.contacts[k].j &&
                       again.contacts[k].xi == first.contacts[k].xi;
            }
            return same;
        });
}
