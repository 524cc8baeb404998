# Type stub of the compiled solver core (solver/src/bindings.cpp).
import numpy as np
from numpy.typing import NDArray

STATUS_RUNNING: int
STATUS_OK: int
STATUS_NONFINITE: int
STATUS_STEP_TOO_SMALL: int
STATUS_DIVERGED: int
STATUS_STEP_BUDGET: int
STATUS_WALL_BUDGET: int
CONFIG_FIELDS: list[str]

def build_info() -> str: ...
def scalar_channel_names() -> list[str]: ...
def memory_bytes(n_elements: float, n_times: float, n_monitor: float) -> float: ...

class RodConfig:
    n_elements: int
    gravity: float
    top_mass: float
    top_inertia: float
    kp: float
    ki: float
    omega_target: float
    top_axial_fixed: int
    top_axial_speed: float
    top_servo_stiffness: float
    bit_mass: float
    bit_inertia: float
    rock_stiffness: float
    bit_pinned: int
    wall_stiffness: float
    wall_friction: float
    friction_regularisation: float
    a1: float
    a2: float
    a3: float
    a4: float
    a5: float
    epsilon: float
    wob: float
    force_from_contact: int
    damping_translational: float
    damping_rotational: float
    integrator: int
    rho_inf: float
    rho_inf_lateral: float
    rtol: float
    atol_position: float
    atol_rotation: float
    dt_initial: float
    dt_min: float
    dt_max: float
    dt_explicit: float
    max_newton_iterations: int
    newton_tol: float
    newton_matrix: int  # 0 analytic, 1 finite differences (verification only)
    def __init__(self) -> None: ...  # every field unset: set all of them before Rod()

class Rod:
    rock_depth: float
    @property
    def n_elements(self) -> int: ...
    @property
    def hook_load(self) -> float: ...
    @property
    def time(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def n_channels(self) -> int: ...
    @property
    def n_outputs_written(self) -> int: ...
    @property
    def failure_index(self) -> int: ...
    @property
    def failure_time(self) -> float: ...
    @property
    def max_penetration(self) -> float: ...
    @property
    def counters(self) -> dict[str, int]: ...
    @property
    def output(self) -> NDArray[np.float64] | None: ...  # read-only, (n_times, n_channels)
    def __init__(
        self,
        config: RodConfig,
        elements: NDArray[np.float64],  # (n, 6): length, area, I, density, E, G per element
        nodes: NDArray[np.float64],  # (n + 1, 2): wall clearance, contact radius per node
        stabiliser_nodes: NDArray[np.int32] | NDArray[np.int64],  # (m,)
        stabilisers: NDArray[np.float64],  # (m, 3): clearance, stiffness, blade radius
        # (k, 10) arc samples: MD, position (3), unit tangent (3), normal (3); None: vertical
        centreline: NDArray[np.float64] | None = None,
    ) -> None: ...
    def init_static(self, imperfection: NDArray[np.float64]) -> None: ...
    def init_state(
        self, x: NDArray[np.float64], q: NDArray[np.float64], hook_load: float
    ) -> None: ...
    def relax_static(self, tol: float = 1e-9, max_iter: int = 50) -> tuple[int, float]: ...
    def centreline_offset(
        self, x: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
    def centreline_at(
        self, md: float
    ) -> tuple[
        tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]
    ]: ...
    def set_output(
        self,
        times: NDArray[np.float64],
        nodes: NDArray[np.int32] | NDArray[np.int64],
        weights: NDArray[np.float64],
    ) -> None: ...
    def advance(self, t_stop: float, max_steps: int = -1, max_wall_time: float = -1.0) -> int: ...
    def get_state(
        self,
    ) -> tuple[
        NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]
    ]: ...
    def set_state(
        self,
        x: NDArray[np.float64],
        v: NDArray[np.float64],
        q: NDArray[np.float64],
        w: NDArray[np.float64],
    ) -> None: ...
    def newton_matrix(
        self, d: NDArray[np.float64], dt: float, analytic: bool = True
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]: ...
    def channels_now(self) -> NDArray[np.float64]: ...
