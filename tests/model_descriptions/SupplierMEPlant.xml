<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="SupplierMEPlant" guid="{a4e1c0d2-7f35-4b8e-9d60-3e9b1c5f7a21}"
  description="Mars entry vehicle, point mass; the importer integrates it"
  generationTool="Supplier hand-written C (Model Exchange)"
  variableNamingConvention="flat" numberOfEventIndicators="2">
  <ModelExchange modelIdentifier="SupplierMEPlant" completedIntegratorStepNotNeeded="true" canNotUseMemoryManagementFunctions="true"/>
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
    <ScalarVariable name="rhoScale" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="Atmospheric density scale"><Real unit="1" start="1.0"/></ScalarVariable>
    <ScalarVariable name="cdScale" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="Drag coefficient scale"><Real unit="1" start="1.0"/></ScalarVariable>
    <ScalarVariable name="clScale" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="Lift coefficient scale"><Real unit="1" start="1.0"/></ScalarVariable>
    <ScalarVariable name="massScale" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="Mass scale"><Real unit="1" start="1.0"/></ScalarVariable>
    <ScalarVariable name="vTrigger" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Speed at which the parachute is triggered"><Real unit="m/s" start="503.0"/></ScalarVariable>
    <ScalarVariable name="beaconPeriod" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Period of the telemetry beacon"><Real unit="s" start="2.5"/></ScalarVariable>
    <ScalarVariable name="bankCmd" valueReference="6" causality="input" description="Bank angle"><Real unit="rad" start="0.0"/></ScalarVariable>
    <ScalarVariable name="posRadius" valueReference="7" causality="output" variability="continuous" initial="exact" description="Distance from the planet centre"><Real unit="m" start="3523100.0" nominal="3400000.0"/></ScalarVariable>
    <ScalarVariable name="posLongitude" valueReference="8" causality="output" variability="continuous" initial="exact" description="Longitude"><Real unit="rad" start="0.0" nominal="0.1"/></ScalarVariable>
    <ScalarVariable name="posLatitude" valueReference="9" causality="output" variability="continuous" initial="exact" description="Latitude"><Real unit="rad" start="0.0" nominal="0.1"/></ScalarVariable>
    <ScalarVariable name="speed" valueReference="10" causality="output" variability="continuous" initial="exact" description="Planet-relative speed"><Real unit="m/s" start="6750.0" nominal="1000.0"/></ScalarVariable>
    <ScalarVariable name="gammaFPA" valueReference="11" causality="output" variability="continuous" initial="exact" description="Flight path angle"><Real unit="rad" start="-0.25132741228718347" nominal="0.1"/></ScalarVariable>
    <ScalarVariable name="headingAngle" valueReference="12" causality="output" variability="continuous" initial="exact" description="Heading from north"><Real unit="rad" start="1.5707963267948966" nominal="1.0"/></ScalarVariable>
    <ScalarVariable name="der(posRadius)" valueReference="13" causality="local" variability="continuous" initial="calculated"><Real unit="m/s" derivative="8"/></ScalarVariable>
    <ScalarVariable name="der(posLongitude)" valueReference="14" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s" derivative="9"/></ScalarVariable>
    <ScalarVariable name="der(posLatitude)" valueReference="15" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s" derivative="10"/></ScalarVariable>
    <ScalarVariable name="der(speed)" valueReference="16" causality="local" variability="continuous" initial="calculated"><Real unit="m/s2" derivative="11"/></ScalarVariable>
    <ScalarVariable name="der(gammaFPA)" valueReference="17" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s" derivative="12"/></ScalarVariable>
    <ScalarVariable name="der(headingAngle)" valueReference="18" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s" derivative="13"/></ScalarVariable>
    <ScalarVariable name="altitudeKm" valueReference="19" causality="output" variability="continuous" initial="calculated" description="Altitude above the reference sphere"><Real unit="km"/></ScalarVariable>
    <ScalarVariable name="dragAcc" valueReference="20" causality="output" variability="continuous" initial="calculated" description="Drag acceleration"><Real unit="m/s2"/></ScalarVariable>
    <ScalarVariable name="liftAcc" valueReference="21" causality="output" variability="continuous" initial="calculated" description="Lift acceleration"><Real unit="m/s2"/></ScalarVariable>
    <ScalarVariable name="dragDot" valueReference="22" causality="output" variability="continuous" initial="calculated" description="Time derivative of the drag acceleration"><Real unit="m/s3"/></ScalarVariable>
    <ScalarVariable name="rangeKm" valueReference="23" causality="output" variability="continuous" initial="calculated" description="Distance flown along the entry great circle"><Real unit="km"/></ScalarVariable>
    <ScalarVariable name="phase" valueReference="0" causality="output" variability="discrete" initial="exact" description="0 in flight, 1 parachute trigger (speed), 2 ground"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="beacon" valueReference="1" causality="output" variability="discrete" initial="exact" description="Telemetry beacons sent (one every beaconPeriod)"><Integer start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="20" dependencies="8 9 10 11 12 13"/>
      <Unknown index="21" dependencies="8 9 10 11 12 13"/>
      <Unknown index="22" dependencies="8 9 10 11 12 13"/>
      <Unknown index="23" dependencies="8 9 10 11 12 13"/>
      <Unknown index="24" dependencies="8 9 10 11 12 13"/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="14" dependencies="8 9 10 11 12 13 7"/>
      <Unknown index="15" dependencies="8 9 10 11 12 13 7"/>
      <Unknown index="16" dependencies="8 9 10 11 12 13 7"/>
      <Unknown index="17" dependencies="8 9 10 11 12 13 7"/>
      <Unknown index="18" dependencies="8 9 10 11 12 13 7"/>
      <Unknown index="19" dependencies="8 9 10 11 12 13 7"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
