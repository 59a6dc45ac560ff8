<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="SupplierMEPlant3" instantiationToken="{a4e1c0d2-7f35-4b8e-9d60-3e9b1c5f7a21}"
  description="Mars entry vehicle, point mass; the importer integrates it"
  generationTool="Supplier hand-written C (Model Exchange)"
  variableNamingConvention="flat">
  <ModelExchange modelIdentifier="SupplierMEPlant3" needsCompletedIntegratorStep="false"/>
  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="km"><BaseUnit m="1" factor="1000.0"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m/s3"><BaseUnit m="1" s="-3"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="600.0" tolerance="1e-08"/>
  <ModelVariables>
    <Float64 name="time" valueReference="999" causality="independent" variability="continuous" unit="s" description="Simulation time"/>
    <Float64 name="rhoScale" valueReference="0" causality="parameter" variability="fixed" unit="1" start="1.0" description="Atmospheric density scale"/>
    <Float64 name="cdScale" valueReference="1" causality="parameter" variability="fixed" unit="1" start="1.0" description="Drag coefficient scale"/>
    <Float64 name="clScale" valueReference="2" causality="parameter" variability="fixed" unit="1" start="1.0" description="Lift coefficient scale"/>
    <Float64 name="massScale" valueReference="3" causality="parameter" variability="fixed" unit="1" start="1.0" description="Mass scale"/>
    <Float64 name="vTrigger" valueReference="4" causality="parameter" variability="fixed" unit="m/s" start="503.0" description="Speed at which the parachute is triggered"/>
    <Float64 name="beaconPeriod" valueReference="5" causality="parameter" variability="fixed" unit="s" start="2.5" description="Period of the telemetry beacon"/>
    <Float64 name="bankCmd" valueReference="6" causality="input" unit="rad" start="0.0" description="Bank angle"/>
    <Float64 name="posRadius" valueReference="7" causality="output" variability="continuous" initial="exact" unit="m" start="3523100.0" nominal="3400000.0" description="Distance from the planet centre"/>
    <Float64 name="posLongitude" valueReference="8" causality="output" variability="continuous" initial="exact" unit="rad" start="0.0" nominal="0.1" description="Longitude"/>
    <Float64 name="posLatitude" valueReference="9" causality="output" variability="continuous" initial="exact" unit="rad" start="0.0" nominal="0.1" description="Latitude"/>
    <Float64 name="speed" valueReference="10" causality="output" variability="continuous" initial="exact" unit="m/s" start="6750.0" nominal="1000.0" description="Planet-relative speed"/>
    <Float64 name="gammaFPA" valueReference="11" causality="output" variability="continuous" initial="exact" unit="rad" start="-0.25132741228718347" nominal="0.1" description="Flight path angle"/>
    <Float64 name="headingAngle" valueReference="12" causality="output" variability="continuous" initial="exact" unit="rad" start="1.5707963267948966" nominal="1.0" description="Heading from north"/>
    <Float64 name="der(posRadius)" valueReference="13" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="7"/>
    <Float64 name="der(posLongitude)" valueReference="14" causality="local" variability="continuous" initial="calculated" unit="rad/s" derivative="8"/>
    <Float64 name="der(posLatitude)" valueReference="15" causality="local" variability="continuous" initial="calculated" unit="rad/s" derivative="9"/>
    <Float64 name="der(speed)" valueReference="16" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="10"/>
    <Float64 name="der(gammaFPA)" valueReference="17" causality="local" variability="continuous" initial="calculated" unit="rad/s" derivative="11"/>
    <Float64 name="der(headingAngle)" valueReference="18" causality="local" variability="continuous" initial="calculated" unit="rad/s" derivative="12"/>
    <Float64 name="altitudeKm" valueReference="19" causality="output" variability="continuous" initial="calculated" unit="km" description="Altitude above the reference sphere"/>
    <Float64 name="dragAcc" valueReference="20" causality="output" variability="continuous" initial="calculated" unit="m/s2" description="Drag acceleration"/>
    <Float64 name="liftAcc" valueReference="21" causality="output" variability="continuous" initial="calculated" unit="m/s2" description="Lift acceleration"/>
    <Float64 name="dragDot" valueReference="22" causality="output" variability="continuous" initial="calculated" unit="m/s3" description="Time derivative of the drag acceleration"/>
    <Float64 name="rangeKm" valueReference="23" causality="output" variability="continuous" initial="calculated" unit="km" description="Distance flown along the entry great circle"/>
    <Float64 name="zTrigger" valueReference="24" causality="local" variability="continuous" initial="calculated" description="speed - vTrigger"/>
    <Float64 name="zGround" valueReference="25" causality="local" variability="continuous" initial="calculated" description="radius - planet radius"/>
    <Int32 name="phase" valueReference="100" causality="output" variability="discrete" initial="exact" start="0" description="0 in flight, 1 parachute trigger (speed), 2 ground"/>
    <Int32 name="beacon" valueReference="101" causality="output" variability="discrete" initial="exact" start="0" description="Telemetry beacons sent (one every beaconPeriod)"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="19" dependencies="7 8 9 10 11 12"/>
    <Output valueReference="20" dependencies="7 8 9 10 11 12"/>
    <Output valueReference="21" dependencies="7 8 9 10 11 12"/>
    <Output valueReference="22" dependencies="7 8 9 10 11 12"/>
    <Output valueReference="23" dependencies="7 8 9 10 11 12"/>
    <Output valueReference="100" dependencies=""/>
    <Output valueReference="101" dependencies=""/>
    <ContinuousStateDerivative valueReference="13" dependencies="7 8 9 10 11 12 6"/>
    <ContinuousStateDerivative valueReference="14" dependencies="7 8 9 10 11 12 6"/>
    <ContinuousStateDerivative valueReference="15" dependencies="7 8 9 10 11 12 6"/>
    <ContinuousStateDerivative valueReference="16" dependencies="7 8 9 10 11 12 6"/>
    <ContinuousStateDerivative valueReference="17" dependencies="7 8 9 10 11 12 6"/>
    <ContinuousStateDerivative valueReference="18" dependencies="7 8 9 10 11 12 6"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="17"/>
    <InitialUnknown valueReference="18"/>
    <InitialUnknown valueReference="19"/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="21"/>
    <InitialUnknown valueReference="22"/>
    <InitialUnknown valueReference="23"/>
    <EventIndicator valueReference="24"/>
    <EventIndicator valueReference="25"/>
  </ModelStructure>
</fmiModelDescription>
