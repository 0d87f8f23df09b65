<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="PI" guid="{6b1f0e7a-2c44-4f0b-9d51-7a3c0f1e2b02}" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="PI"/>
  <CoSimulation modelIdentifier="PI" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <ScalarVariable name="I" valueReference="0" causality="local" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="der(I)" valueReference="1" causality="local" variability="continuous"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="r" valueReference="2" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="3" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="4" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="kp" valueReference="5" causality="parameter" variability="fixed"><Real start="0.5"/></ScalarVariable>
    <ScalarVariable name="ki" valueReference="6" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="5" dependencies="1 3 4"/></Outputs>
    <Derivatives><Unknown index="2" dependencies="3 4"/></Derivatives>
    <InitialUnknowns><Unknown index="2" dependencies="3 4"/><Unknown index="5" dependencies="1 3 4 6 7"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
