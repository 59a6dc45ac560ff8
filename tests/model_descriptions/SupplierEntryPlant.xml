<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="SupplierEntryPlant" guid="{5b0f6a2e-9c1d-4e4f-8a51-0c2e7d3b9f10}"
  description="Mars entry vehicle, point mass, RK4; stops at V_stop" generationTool="Supplier hand-written C"
  variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="SupplierEntryPlant" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="deg"><BaseUnit rad="1" factor="0.017453292519943295"/></Unit>
    <Unit name="km"><BaseUnit m="1" factor="1000.0"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m/s3"><BaseUnit m="1" s="-3"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="600.0" stepSize="0.1"/>
  <ModelVariables>
  <ScalarVariable name="k_rho" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="Atmospheric density factor"><Real unit="1" start="1.0"/></ScalarVariable>
  <ScalarVariable name="k_cd" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="Drag coefficient factor"><Real unit="1" start="1.0"/></ScalarVariable>
  <ScalarVariable name="k_cl" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="Lift coefficient factor"><Real unit="1" start="1.0"/></ScalarVariable>
  <ScalarVariable name="k_m" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="Vehicle mass factor"><Real unit="1" start="1.0"/></ScalarVariable>
  <ScalarVariable name="V_stop" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Speed at which the flight ends"><Real unit="m/s" start="503.0"/></ScalarVariable>
  <ScalarVariable name="sigma_deg" valueReference="5" causality="input" description="Bank angle command"><Real unit="deg" start="0.0"/></ScalarVariable>
  <ScalarVariable name="h" valueReference="6" causality="output" initial="calculated" description="Altitude above the reference sphere"><Real unit="km"/></ScalarVariable>
  <ScalarVariable name="r" valueReference="7" causality="output" initial="calculated" description="Radius from the planet centre"><Real unit="m"/></ScalarVariable>
  <ScalarVariable name="V" valueReference="8" causality="output" initial="calculated" description="Planet-relative speed"><Real unit="m/s"/></ScalarVariable>
  <ScalarVariable name="gamma" valueReference="9" causality="output" initial="calculated" description="Flight path angle"><Real unit="deg"/></ScalarVariable>
  <ScalarVariable name="lon" valueReference="10" causality="output" initial="calculated" description="Longitude"><Real unit="deg"/></ScalarVariable>
  <ScalarVariable name="lat" valueReference="11" causality="output" initial="calculated" description="Latitude"><Real unit="deg"/></ScalarVariable>
  <ScalarVariable name="psi" valueReference="12" causality="output" initial="calculated" description="Heading angle from north"><Real unit="deg"/></ScalarVariable>
  <ScalarVariable name="drag" valueReference="13" causality="output" initial="calculated" description="Drag acceleration"><Real unit="m/s2"/></ScalarVariable>
  <ScalarVariable name="lift" valueReference="14" causality="output" initial="calculated" description="Lift acceleration"><Real unit="m/s2"/></ScalarVariable>
  <ScalarVariable name="Ddot" valueReference="15" causality="output" initial="calculated" description="Time derivative of the drag acceleration"><Real unit="m/s3"/></ScalarVariable>
  <ScalarVariable name="s_down" valueReference="16" causality="output" initial="calculated" description="Downrange distance from the entry point"><Real unit="km"/></ScalarVariable>
    <ScalarVariable name="done" valueReference="0" causality="output" variability="discrete" initial="calculated" description="True once the speed has fallen to V_stop"><Boolean/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
