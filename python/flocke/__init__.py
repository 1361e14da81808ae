"""Flocke from Python: brains, versions, sessions and jobs on a flocke-server, and the brain
itself, over the same C++ library as the `flocke` command line and flocke-robot.

    import flocke
    client = flocke.connect()              # $FLOCKE_SERVER / $FLOCKE_TOKEN, as the CLI
    state = client.pull("rex")             # a flocke.State: tensors are numpy arrays
    state["snn.v"][:] = 0                  # change it in place ...
    client.push("rex", state, message="reset v")   # ... and push it on the version pulled
    frames = client.frames(session_id)     # numpy structured array, flocke.frame_dtype()
    df = client.to_pandas(session_id)      # the same as a DataFrame (CSV export's columns)
    for frame in client.live(session_id):  # a live session's frames as they arrive
        print(frame["competence"])
    for progress in client.watch(job_id):  # a training job's progress
        print(progress.progress)

    brain = flocke.Brain(body="freenove", seed=7)   # drive a brain from your own simulator
    commands = brain.step(sensors)         # flocke.Sensors in, 12 float32 commands out

Errors are flocke.Error subclasses by cause: NotFound, Conflict, Unauthorized,
PermissionDenied, InvalidArgument, Unavailable (try again), LinkLost (the link went
mid-call), InternalError, ... with the server's message.
"""

from . import records  # noqa: F401  (the native module makes its Records from it)
from ._native import (  # noqa: F401
    DEFAULT_SERVER,
    Brain,
    Client,
    Conflict,
    Corrupt,
    Error,
    InternalError,
    InvalidArgument,
    IoError,
    JobProgress,
    LinkLost,
    LiveFrames,
    NotFound,
    PermissionDenied,
    ProtocolError,
    SchemaError,
    Sensors,
    State,
    StepReport,
    SyntheticBody,
    TooLarge,
    Unauthorized,
    Unavailable,
    connect,
    frame_dtype,
)
from .frames import to_pandas  # noqa: F401
from .records import Record  # noqa: F401


def _client_to_pandas(self, session_id):
    """Every stored frame of a session as a pandas DataFrame (see flocke.to_pandas)."""
    return to_pandas(self.frames(session_id))


Client.to_pandas = _client_to_pandas
