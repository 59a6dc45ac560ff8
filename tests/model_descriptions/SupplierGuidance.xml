<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="SupplierGuidance" guid="{a3c9e1f4-2b6d-4f08-9e7a-61d0b5c4e2a7}"
  description="Velocity-scheduled bank angle with altitude feedback" generationTool="Supplier hand-written C"
  variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="SupplierGuidance" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="deg"><BaseUnit rad="1" factor="0.017453292519943295"/></Unit>
    <Unit name="deg/km"><BaseUnit rad="1" m="-1" factor="1.7453292519943296e-05"/></Unit>
    <Unit name="km"><BaseUnit m="1" factor="1000.0"/></Unit>
    <Unit name="km/s"><BaseUnit m="1" s="-1" factor="1000.0"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="600.0" stepSize="0.1"/>
  <ModelVariables>
  <ScalarVariable name="sigma0_deg" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="Bank angle at entry speed"><Real unit="deg" start="54.045"/></ScalarVariable>
  <ScalarVariable name="sigmaf_deg" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="Bank angle at final speed"><Real unit="deg" start="47.72"/></ScalarVariable>
  <ScalarVariable name="v0_kms" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="Entry speed of the schedule"><Real unit="km/s" start="6.75"/></ScalarVariable>
  <ScalarVariable name="vf_kms" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="Final speed of the schedule"><Real unit="km/s" start="0.503"/></ScalarVariable>
  <ScalarVariable name="alt0_km" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="Reference altitude at entry speed"><Real unit="km" start="126.1"/></ScalarVariable>
  <ScalarVariable name="altf_km" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="Reference altitude at final speed"><Real unit="km" start="10.0"/></ScalarVariable>
  <ScalarVariable name="k_alt" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="Bank correction per km above the reference"><Real unit="deg/km" start="0.0"/></ScalarVariable>
  <ScalarVariable name="v_nav_kms" valueReference="7" causality="input" description="Navigated speed"><Real unit="km/s" start="6.75"/></ScalarVariable>
  <ScalarVariable name="alt_nav_km" valueReference="8" causality="input" description="Navigated altitude"><Real unit="km" start="126.1"/></ScalarVariable>
  <ScalarVariable name="bank_cmd_deg" valueReference="9" causality="output" initial="calculated" description="Bank angle command"><Real unit="deg"/></ScalarVariable>
    <ScalarVariable name="steps" valueReference="0" causality="output" variability="discrete" initial="calculated" description="Number of guidance steps taken"><Integer/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="10" dependencies="8 9"/>
      <Unknown index="11" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10"/>
      <Unknown index="11"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
