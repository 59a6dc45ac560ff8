<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="EntryPlantC" instantiationToken="{4d9ce3ec-9f8c-6d52-580f-3828241bab0c}" description="Point-mass Mars entry vehicle (native C): exponential atmosphere, multiplicative dispersions, RK4 with located events; bank input in degrees. Co-simulation and Model Exchange" generationTool="entry-cosim native build (C, FMI 3.0 headers)" variableNamingConvention="flat">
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
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="1000.0" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="48" causality="independent" variability="continuous" description="Simulation time" unit="s"/>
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
    <Float64 name="bank_cmd_deg" valueReference="22" description="Commanded bank angle sigma in degrees, held over the step" causality="input" variability="continuous" unit="deg" start="0.0"/>
    <Float64 name="t_state" valueReference="23" description="Time of the state the outputs describe: the communication time, or the event time once the flight has ended" causality="output" variability="continuous" unit="s"/>
    <Float64 name="altitude" valueReference="24" description="Altitude h = r - r0" causality="output" variability="continuous" unit="m"/>
    <Float64 name="r" valueReference="25" description="Radial distance r from the centre of Mars" causality="output" variability="continuous" unit="m"/>
    <Float64 name="speed" valueReference="26" description="Speed V relative to the (non-rotating) planet" causality="output" variability="continuous" unit="m/s"/>
    <Float64 name="gamma" valueReference="27" description="Flight-path angle gamma" causality="output" variability="continuous" unit="rad"/>
    <Float64 name="chi" valueReference="28" description="Heading angle chi, from north towards east" causality="output" variability="continuous" unit="rad"/>
    <Float64 name="longitude" valueReference="29" description="Longitude phi" causality="output" variability="continuous" unit="rad"/>
    <Float64 name="latitude" valueReference="30" description="Latitude theta" causality="output" variability="continuous" unit="rad"/>
    <Float64 name="downrange" valueReference="31" description="Arc length from the entry point along the entry great circle" causality="output" variability="continuous" unit="m"/>
    <Float64 name="crossrange" valueReference="32" description="Arc length off the entry great circle, positive to the left" causality="output" variability="continuous" unit="m"/>
    <Float64 name="density" valueReference="33" description="Atmospheric density rho" causality="output" variability="continuous" unit="kg/m3"/>
    <Float64 name="drag_acc" valueReference="34" description="Drag acceleration D as the accelerometers measure it" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="lift_acc" valueReference="35" description="Lift acceleration L as the accelerometers measure it" causality="output" variability="continuous" unit="m/s2"/>
    <Float64 name="drag_acc_rate" valueReference="36" description="True drag rate dD/dt (the 'measured' drag-rate source)" causality="output" variability="continuous" unit="m/s3"/>
    <Float64 name="gravity" valueReference="37" description="Gravitational acceleration g = mu / r^2" causality="output" variability="continuous" unit="m/s2"/>
    <Int32 name="flight_end" valueReference="38" description="0 in flight; once the flight has ended (at the event inside the step): 1 velocity trigger, 2 ground impact, 3 skip-out" causality="output" variability="discrete"/>
    <Float64 name="der(r)" valueReference="39" description="Time derivative of the continuous state r" causality="local" variability="continuous" derivative="25" unit="m/s"/>
    <Float64 name="der(longitude)" valueReference="40" description="Time derivative of the continuous state longitude" causality="local" variability="continuous" derivative="29" unit="rad/s"/>
    <Float64 name="der(latitude)" valueReference="41" description="Time derivative of the continuous state latitude" causality="local" variability="continuous" derivative="30" unit="rad/s"/>
    <Float64 name="der(speed)" valueReference="42" description="Time derivative of the continuous state speed" causality="local" variability="continuous" derivative="26" unit="m/s2"/>
    <Float64 name="der(gamma)" valueReference="43" description="Time derivative of the continuous state gamma" causality="local" variability="continuous" derivative="27" unit="rad/s"/>
    <Float64 name="der(chi)" valueReference="44" description="Time derivative of the continuous state chi" causality="local" variability="continuous" derivative="28" unit="rad/s"/>
    <Float64 name="trigger_indicator" valueReference="45" description="speed - trigger_velocity [m/s]: the velocity trigger when it falls through 0" causality="local" variability="continuous"/>
    <Float64 name="impact_indicator" valueReference="46" description="r - planet_radius [m]: ground impact when it falls through 0" causality="local" variability="continuous"/>
    <Float64 name="skip_out_indicator" valueReference="47" description="planet_radius + skip_out_altitude - r [m]: skip-out when it falls through 0" causality="local" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="23" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="24" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="25" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="26" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="27" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="28" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="29" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="30" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="31" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="32" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="33" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="34" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="35" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="36" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="37" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <Output valueReference="38" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="39" dependencies="22 25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="40" dependencies="22 25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="41" dependencies="22 25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="42" dependencies="22 25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="43" dependencies="22 25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="44" dependencies="22 25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="23"/>
    <InitialUnknown valueReference="24"/>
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
    <EventIndicator valueReference="45" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <EventIndicator valueReference="46" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <EventIndicator valueReference="47" dependencies="25 29 30 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
