"""Recording a run to MCAP and replaying it open-loop (``lrp run --record``, ``lrp replay``).

A layer above the runtime, like the simulator: it uses `lrp.runtime` and the `mcap` package,
and the command line composes it. `channels` says what is written where (JSON messages with
JSON schemas, so Foxglove can open the files), `recorder` writes a run as it happens
(through `mcap_writer`), `reader` reads a file back (also one cut short), `replay` re-runs
a recorded program, or an edited one, against the recorded inputs and reports where its
behaviour diverges.
"""

from .reader import Recording, RecordingError, read_recording
from .recorder import Recorder, RecordingPort
from .replay import ReplayResult, replay

__all__ = ["Recorder", "Recording", "RecordingError", "RecordingPort", "ReplayResult",
           "read_recording", "replay"]
