"""Parameters of the Mars entry plant, in SI units.

Sources: the paper (Yan & He, "Drag-tracking guidance for entry vehicles without drag rate
measurement"), Section 4 and Table 1, and the Mars constants used by its reference
(Wang & Guo 2014): reference radius r0, gravitational parameter mu, surface density rho0
and scale height h_s of the exponential atmosphere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from .actuator import limits_problems

DEG = math.pi / 180.0
_ACTUATOR = ("bank_rate_limit", "bank_acceleration_limit")


@dataclass(frozen=True)
class PlantParameters:
    """Everything the plant needs; every field is also an FMU parameter of the same name.

    Planet (non-rotating Mars, exponential atmosphere):
      planet_radius [m]        r0, reference radius; altitude h = r - r0
      mu [m^3/s^2]             gravitational parameter, g = mu / r^2
      density_surface [kg/m^3] rho0, density at r0
      scale_height [m]         h_s
    Vehicle:
      mass [kg], reference_area [m^2], lift_to_drag [-], ballistic_coefficient [kg/m^2]
      (m / (C_D S)); C_D and C_L = (L/D) C_D follow from these with the nominal mass.
    Dispersions (multiplicative, 1.0 nominal): mass_factor, density_factor, cl_factor, cd_factor.
    Entry state (Table 1), heading measured from north towards east:
      initial_altitude [m], initial_velocity [m/s], initial_flight_path_angle [rad],
      initial_longitude [rad], initial_latitude [rad], initial_heading [rad]
    End of flight:
      trigger_velocity [m/s]   the flight ends when V falls to this value
      skip_out_altitude [m]    ... or ends as a skip-out when the vehicle climbs above this
    Integrator:
      max_step [s]             largest internal RK4 step; each communication step is split
                               into equal substeps no longer than this
    Accelerometers (plant.sensors; the measured drag and lift accelerations):
      accel_noise_std [m/s^2]  standard deviation of white noise, one draw per sensor sample
      accel_bias [m/s^2]       constant bias
      accel_quantization [m/s^2] quantization step (0: none)
      sensor_period [s]        sensor sample period; the noise is held between samples
      noise_seed [-]           seed of the noise (a whole number >= 0)
      accel_average_period [s] 0 (default): the accelerometers give the instantaneous drag
                               and lift; P > 0: an integrating accelerometer (an IMU's
                               velocity increments): the mean over the last completed
                               window [t0 + jP, t0 + (j+1)P], held until the next completes
                               (so it lags the true value by about P/2)
    Bank-angle actuator (plant.actuator; 0 = no limit, both 0 = the flown bank is the command):
      bank_rate_limit [rad/s]          |sigma'| bound of the flown bank
      bank_acceleration_limit [rad/s^2] |sigma''| bound of the flown bank
    """

    planet_radius: float = 3397.0e3
    mu: float = 4.2828e13
    density_surface: float = 0.0158
    scale_height: float = 9354.5
    mass: float = 992.0
    reference_area: float = 16.0
    lift_to_drag: float = 0.18
    ballistic_coefficient: float = 115.0
    mass_factor: float = 1.0
    density_factor: float = 1.0
    cl_factor: float = 1.0
    cd_factor: float = 1.0
    initial_altitude: float = 126.1e3
    initial_velocity: float = 6750.0
    initial_flight_path_angle: float = -14.4 * DEG
    initial_longitude: float = 0.0
    initial_latitude: float = 0.0
    initial_heading: float = 90.0 * DEG
    trigger_velocity: float = 503.0
    skip_out_altitude: float = 150.0e3
    max_step: float = 0.1
    accel_noise_std: float = 0.0
    accel_bias: float = 0.0
    accel_quantization: float = 0.0
    sensor_period: float = 0.01
    noise_seed: int = 0
    accel_average_period: float = 0.0
    bank_rate_limit: float = 0.0
    bank_acceleration_limit: float = 0.0

    @property
    def drag_coefficient(self) -> float:
        """C_D, nominal value times cd_factor."""
        return self.mass / (self.ballistic_coefficient * self.reference_area) * self.cd_factor

    @property
    def lift_coefficient(self) -> float:
        """C_L, nominal (L/D) C_D times cl_factor."""
        nominal_cd = self.mass / (self.ballistic_coefficient * self.reference_area)
        return self.lift_to_drag * nominal_cd * self.cl_factor

    @property
    def flown_mass(self) -> float:
        """Actual mass, nominal mass times mass_factor [kg]."""
        return self.mass * self.mass_factor

    def problems(self) -> list[str]:
        """Every non-physical value, as 'name = value: reason'. Empty when all is well."""
        out = []
        positive = (
            "planet_radius", "mu", "density_surface", "scale_height", "mass", "reference_area",
            "ballistic_coefficient", "mass_factor", "density_factor", "cd_factor",
            "initial_velocity", "trigger_velocity", "max_step", "sensor_period",
        )
        for name in ("accel_noise_std", "accel_quantization", "accel_average_period"):
            value = getattr(self, name)
            if math.isfinite(value) and value < 0.0:
                out.append(f"{name} = {value}: must be >= 0")
        seed = self.noise_seed
        if isinstance(seed, bool) or not float(seed).is_integer() or seed < 0:
            out.append(f"noise_seed = {seed}: must be a whole number >= 0")
        out += limits_problems(self.bank_rate_limit, self.bank_acceleration_limit)
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _ACTUATOR:  # said by limits_problems
                continue
            if not math.isfinite(value):
                out.append(f"{f.name} = {value}: must be a finite number")
            elif f.name in positive and value <= 0.0:
                out.append(f"{f.name} = {value}: must be > 0")
        if not out:
            if self.lift_to_drag < 0.0 or self.cl_factor < 0.0:
                out.append("lift_to_drag and cl_factor must be >= 0")
            if not -math.pi / 2 < self.initial_flight_path_angle < math.pi / 2:
                out.append(
                    f"initial_flight_path_angle = {self.initial_flight_path_angle}: "
                    "must lie in (-pi/2, pi/2) rad"
                )
            if not -math.pi / 2 < self.initial_latitude < math.pi / 2:
                out.append(f"initial_latitude = {self.initial_latitude}: must lie in "
                           "(-pi/2, pi/2) rad (the equations are singular at the poles)")
            if self.initial_altitude <= 0.0:
                out.append(f"initial_altitude = {self.initial_altitude}: must be > 0")
            if self.trigger_velocity >= self.initial_velocity:
                out.append(
                    f"trigger_velocity = {self.trigger_velocity}: must be below "
                    f"initial_velocity = {self.initial_velocity}"
                )
            if self.skip_out_altitude <= self.initial_altitude:
                out.append(
                    f"skip_out_altitude = {self.skip_out_altitude}: must be above "
                    f"initial_altitude = {self.initial_altitude}"
                )
        return out
