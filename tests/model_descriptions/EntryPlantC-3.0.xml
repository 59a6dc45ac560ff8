<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="EntryPlantC" instantiationToken="{7a03df02-54b6-e78e-3b8a-0aebefb7a775}" description="Point-mass Mars entry vehicle (native C): exponential atmosphere, multiplicative dispersions, RK4 with located events; bank input in degrees. Co-simulation and Model Exchange" generationTool="entry-cosim native build (C, FMI 3.0 headers)" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="EntryPlantC" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" needsCompletedIntegratorStep="false"/>
  <CoSimulation modelIdentifier="EntryPlantC" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesIntermediateUpdate="false"/>
  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="deg">
      <BaseUnit rad="1" factor="0.017453292519943295"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg/m2">
      <BaseUnit kg="1" m="-2"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="m/s3">
      <BaseUnit m="1" s="-3"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="m3/s2">
      <BaseUnit m="3" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="1000.0" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="51" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="planet_radius" valueReference="0" description="Reference radius r0 of Mars; altitude h = r - r0" causality="parameter" variability="fixed" unit="m" min="0.0" start="3397000.0"/>
    <Float64 name="mu" valueReference="1" description="Gravitational parameter of Mars, g = mu / r^2" causality="parameter" variability="fixed" unit="m3/s2" min="0.0" start="42828000000000.0"/>
    <Float64 name="density_surface" valueReference="2" description="Atmospheric density rho0 at r0" causality="parameter" variability="fixed" unit="kg/m3" min="0.0" start="0.0158"/>
    <Float64 name="scale_height" valueReference="3" description="Scale height h_s of the exponential atmosphere" causality="parameter" variability="fixed" unit="m" min="0.0" start="9354.5"/>
    <Float64 name="mass" valueReference="4" description="Nominal vehicle mass" causality="parameter" variability="fixed" unit="kg" min="0.0" start="992.0"/>
    <Float64 name="reference_area" valueReference="5" description="Aerodynamic reference area S" causality="parameter" variability="fixed" unit="m2" min="0.0" start="16.0"/>
    <Float64 name="lift_to_drag" valueReference="6" description="Nominal lift-to-drag ratio C_L / C_D" causality="parameter" variability="fixed" unit="1" min="0.0" start="0.18"/>
    <Float64 name="ballistic_coefficient" valueReference="7" description="Nominal ballistic coefficient m / (C_D S)" causality="parameter" variability="fixed" unit="kg/m2" min="0.0" start="115.0"/>
    <Float64 name="mass_factor" valueReference="8" description="Dispersion: flown mass = mass * mass_factor" causality="parameter" variability="fixed" unit="1" min="0.0" start="1.0"/>
    <Float64 name="density_factor" valueReference="9" description="Dispersion: density = density_factor * rho0 exp(-h / h_s)" causality="parameter" variability="fixed" unit="1" min="0.0" start="1.0"/>
    <Float64 name="cl_factor" valueReference="10" description="Dispersion: C_L = cl_factor * nominal C_L" causality="parameter" variability="fixed" unit="1" min="0.0" start="1.0"/>
    <Float64 name="cd_factor" valueReference="11" description="Dispersion: C_D = cd_factor * nominal C_D" causality="parameter" variability="fixed" unit="1" min="0.0" start="1.0"/>
    <Float64 name="initial_altitude" valueReference="12" description="Entry altitude h0" causality="parameter" variability="fixed" unit="m" start="126100.0"/>
    <Float64 name="initial_velocity" valueReference="13" description="Entry velocity V0" causality="parameter" variability="fixed" unit="m/s" min="0.0" start="6750.0"/>
    <Float64 name="initial_flight_path_angle" valueReference="14" description="Entry flight-path angle gamma0" causality="parameter" variability="fixed" unit="rad" start="-0.25132741228718347"/>
    <Float64 name="initial_longitude" valueReference="15" description="Entry longitude" causality="parameter" variability="fixed" unit="rad" start="0.0"/>
    <Float64 name="initial_latitude" valueReference="16" description="Entry latitude" causality="parameter" variability="fixed" unit="rad" start="0.0"/>
    <Float64 name="initial_heading" valueReference="17" description="Entry heading chi0, from north towards east (east = pi/2)" causality="parameter" variability="fixed" unit="rad" start="1.5707963267948966"/>
    <Float64 name="trigger_velocity" valueReference="18" description="The flight ends when the velocity falls to this value" causality="parameter" variability="fixed" unit="m/s" min="0.0" start="503.0"/>
    <Float64 name="skip_out_altitude" valueReference="19" description="The flight ends as a skip-out above this altitude" causality="parameter" variability="fixed" unit="m" start="150000.0"/>
    <Float64 name="max_step" valueReference="20" description="Largest internal RK4 step (each communication step is split into equal substeps no longer than this)" causality="parameter" variability="fixed" unit="s" min="0.0" start="0.1"/>
    <Float64 name="accel_average_period" valueReference="21" description="Integrating accelerometer: 0 gives the instantaneous drag and lift; P &gt; 0 gives their mean over the last completed window [t0 + jP, t0 + (j+1)P] (velocity increments / P), held until the next completes" causality="parameter" variability="fixed" unit="s" min="0.0" start="0.0"/>
    <Float64 name="bank_rate_limit" valueReference="22" description="Bank actuator: bound on the magnitude of the flown bank's rate (0: no limit; both limits 0: the flown bank is the command)" causality="parameter" variability="fixed" unit="rad/s" min="0.0" start="0.0"/>
    <Float64 name="bank_acceleration_limit" valueReference="23" description="Bank actuator: bound on the magnitude of the flown bank's acceleration (0: no limit); the bank moves time-optimally to the held command, the shorter way round, starting at rest on the first command" causality="parameter" variability="fixed" unit="rad/s2" min="0.0" start="0.0"/>
    <Float64 name="bank_cmd_deg" valueReference="24" description="Commanded bank angle sigma in degrees, held over the step" causality="input" variability="continuous" unit="deg" start="0.0"/>
    <Float64 name="t_state" valueReference="25" description="Time of the state the outputs describe: the communication time, or the event time once the flight has ended" causality="output" variability="continuous" unit="s"/>
    <Float64 name="altitude" valueReference="26" description="Altitude h = r - r0" causality="output" variability="continuous" unit="m"/>
    <Float64 name="r" valueReference="27" description="Radial distance r from the centre of Mars" causality="output" variability="continuous" unit="m"/>
    <Float64 name="speed" valueReference="28" description="Speed V relative to the (non-rotating) planet" causality="output" variability="continuous" unit="m/s"/>
    <Float64 name="gamma" valueReference="29" description="Flight-path angle gamma" causality="output" variability="continuous" unit="rad"/>
    <Float64 name="chi" valueReference="30" description="Heading angle chi, from north towards east" causality="output" variability="continuous" unit="rad"/>
    <Float64 name="longitude" valueReference="31" description="Longitude phi" causality="output" variability="continuous" unit="rad"/>
    <Float64 name="latitude" valueReference="32" description="Latitude theta" causality="output" variability="continuous" unit="rad"/>
    <Float64 name="downrange" valueReference="33" description="Arc length from the entry point along the entry great circle" causality="output" variability="continuous" unit="m"/>
    <Float64 name="crossrange" valueReference="34" description="Arc length off the entry great circle, positive to the left" causality="output" variability="continuous" unit="m"/>
    <Float64 name="density" valueReference="35" description="Atmospheric density rho" causality="output" variability="continuous" unit="kg/m3"/>
    <Float64 name="drag_acc" valueReference="36" description="Drag acceleration D as the accelerometers measure it" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="lift_acc" valueReference="37" description="Lift acceleration L as the accelerometers measure it" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="drag_acc_rate" valueReference="38" description="True drag rate dD/dt (the 'measured' drag-rate source)" causality="output" variability="continuous" unit="m/s3"/>
    <Float64 name="gravity" valueReference="39" description="Gravitational acceleration g = mu / r^2" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="bank_angle_flown" valueReference="40" description="Bank angle actually flown (the actuator's), in [-pi, pi): the bank input until the first step (the actuator starts at rest on the first command), then the actuator's bank; with both bank limits 0 the command held over the last step" causality="output" variability="continuous" unit="rad"/>
    <Int32 name="flight_end" valueReference="41" description="0 in flight; once the flight has ended (at the event inside the step): 1 velocity trigger, 2 ground impact, 3 skip-out" causality="output" variability="discrete"/>
    <Float64 name="der(r)" valueReference="42" description="Time derivative of the continuous state r" causality="local" variability="continuous" derivative="27" unit="m/s"/>
    <Float64 name="der(longitude)" valueReference="43" description="Time derivative of the continuous state longitude" causality="local" variability="continuous" derivative="31" unit="rad/s"/>
    <Float64 name="der(latitude)" valueReference="44" description="Time derivative of the continuous state latitude" causality="local" variability="continuous" derivative="32" unit="rad/s"/>
    <Float64 name="der(speed)" valueReference="45" description="Time derivative of the continuous state speed" causality="local" variability="continuous" derivative="28" unit="m/s2"/>
    <Float64 name="der(gamma)" valueReference="46" description="Time derivative of the continuous state gamma" causality="local" variability="continuous" derivative="29" unit="rad/s"/>
    <Float64 name="der(chi)" valueReference="47" description="Time derivative of the continuous state chi" causality="local" variability="continuous" derivative="30" unit="rad/s"/>
    <Float64 name="trigger_indicator" valueReference="48" description="speed - trigger_velocity [m/s]: the velocity trigger when it falls through 0" causality="local" variability="continuous"/>
    <Float64 name="impact_indicator" valueReference="49" description="r - planet_radius [m]: ground impact when it falls through 0" causality="local" variability="continuous"/>
    <Float64 name="skip_out_indicator" valueReference="50" description="planet_radius + skip_out_altitude - r [m]: skip-out when it falls through 0" causality="local" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="25" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="26" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="27" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="28" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="29" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="30" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="31" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="32" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="33" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="34" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="35" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="36" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="37" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="38" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="39" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="40" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="41" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="42" dependencies="24 27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="43" dependencies="24 27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="44" dependencies="24 27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="45" dependencies="24 27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="46" dependencies="24 27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="47" dependencies="24 27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="25"/>
    <InitialUnknown valueReference="26"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="32"/>
    <InitialUnknown valueReference="33"/>
    <InitialUnknown valueReference="34"/>
    <InitialUnknown valueReference="35"/>
    <InitialUnknown valueReference="36"/>
    <InitialUnknown valueReference="37"/>
    <InitialUnknown valueReference="38"/>
    <InitialUnknown valueReference="39"/>
    <InitialUnknown valueReference="40"/>
    <InitialUnknown valueReference="41"/>
    <InitialUnknown valueReference="42"/>
    <InitialUnknown valueReference="43"/>
    <InitialUnknown valueReference="44"/>
    <InitialUnknown valueReference="45"/>
    <InitialUnknown valueReference="46"/>
    <InitialUnknown valueReference="47"/>
    <EventIndicator valueReference="48" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <EventIndicator valueReference="49" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <EventIndicator valueReference="50" dependencies="27 31 32 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
