<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DoubleInvertedPendulum" guid="{b8951b31-3f1e-04df-2587-26238ebb9d06}" description="Double inverted pendulum on a cart: two rods hinged independently on a cart driven by a horizontal force" generationTool="fmu-core 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="DoubleInvertedPendulum" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="DoubleInvertedPendulum" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="2" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
      <DisplayUnit name="deg/s2" factor="57.29577951308232"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Solver" description="Integration method used inside fmi2DoStep">
      <Enumeration>
        <Item name="dopri5" value="1" description="Dormand-Prince 5(4), adaptive step size with error control (6 evaluations per step)"/>
        <Item name="dop853" value="2" description="Dormand-Prince 8(5,3) after Hairer&apos;s DOP853, adaptive step size with error control (12 evaluations per step), cheapest at tight tolerances and long steps"/>
        <Item name="rk4" value="3" description="Classical Runge-Kutta 4 at a fixed internal step of at most fixed_step, no error control"/>
        <Item name="auto" value="4" description="The default: adaptive step size with error control; a step that must land on the next communication point (inputs were set) takes the embedded pair that needs the fewest evaluations at the step sizes the error control proposes, Ralston 3(2) (2 per step and 1 where the next step starts: no derivative at the end of the step), Bogacki-Shampine 3(2) (3 per step), dopri5 or dop853, and the others dop853"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialization, steps, resets and termination"/>
    <Category name="logStatusWarning" description="Calls that returned fmi2Warning"/>
    <Category name="logStatusDiscard" description="Calls that returned fmi2Discard"/>
    <Category name="logStatusError" description="Calls that returned fmi2Error"/>
    <Category name="logStatusFatal" description="Calls that returned fmi2Fatal"/>
    <Category name="logFmiCall" description="Every call of an FMI function, with its arguments"/>
    <Category name="logAll" description="Everything above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" tolerance="0.00000001" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="m1" valueReference="0" description="Mass of the cart" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="m2" valueReference="1" description="Tip mass of the first rod" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="m3" valueReference="2" description="Tip mass of the second rod" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="l2" valueReference="3" description="Length of the first rod" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="l3" valueReference="4" description="Length of the second rod" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="5" description="Gravitational acceleration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="tau" valueReference="10" description="Horizontal force on the cart" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="q1" valueReference="20" description="Cart position" causality="output" variability="continuous" initial="exact">
      <Real unit="m" start="0" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="q2" valueReference="21" description="Angle of the first rod from the upward vertical" causality="output" variability="continuous" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.1" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="q3" valueReference="22" description="Angle of the second rod from the upward vertical" causality="output" variability="continuous" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.1" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="dq1" valueReference="23" description="Cart velocity" causality="output" variability="continuous" initial="exact">
      <Real unit="m/s" start="0" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="dq2" valueReference="24" description="Angular velocity of the first rod" causality="output" variability="continuous" initial="exact">
      <Real unit="rad/s" displayUnit="deg/s" start="0" nominal="5"/>
    </ScalarVariable>
    <ScalarVariable name="dq3" valueReference="25" description="Angular velocity of the second rod" causality="output" variability="continuous" initial="exact">
      <Real unit="rad/s" displayUnit="deg/s" start="0" nominal="5"/>
    </ScalarVariable>
    <ScalarVariable name="der(q1)" valueReference="30" description="Time derivative of q1" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="8"/>
    </ScalarVariable>
    <ScalarVariable name="der(q2)" valueReference="31" description="Time derivative of q2" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s" derivative="9"/>
    </ScalarVariable>
    <ScalarVariable name="der(q3)" valueReference="32" description="Time derivative of q3" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s" derivative="10"/>
    </ScalarVariable>
    <ScalarVariable name="der(dq1)" valueReference="33" description="Time derivative of dq1" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="11"/>
    </ScalarVariable>
    <ScalarVariable name="der(dq2)" valueReference="34" description="Time derivative of dq2" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2" derivative="12"/>
    </ScalarVariable>
    <ScalarVariable name="der(dq3)" valueReference="35" description="Time derivative of dq3" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2" derivative="13"/>
    </ScalarVariable>
    <ScalarVariable name="kinetic_energy" valueReference="40" description="Kinetic energy T = 1/2 q&apos;^T M(q) q&apos;" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="potential_energy" valueReference="41" description="Potential energy U = g (m2 l2 cos q2 + m3 l3 cos q3)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="energy" valueReference="42" description="Total energy T + U" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="solver" valueReference="1000000000" description="Integrator inside fmi2DoStep; the adaptive ones keep the local error below the experiment&apos;s relative tolerance (fmi2SetupExperiment, else the DefaultExperiment tolerance) times (nominal + |x|) of each state" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Solver" start="4"/>
    </ScalarVariable>
    <ScalarVariable name="fixed_step" valueReference="1000000001" description="Largest internal step of the fixed-step method (rk4), shortened to land exactly on each communication point; must be finite and &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="8" dependencies="8" dependenciesKind="constant"/>
      <Unknown index="9" dependencies="9" dependenciesKind="constant"/>
      <Unknown index="10" dependencies="10" dependenciesKind="constant"/>
      <Unknown index="11" dependencies="11" dependenciesKind="constant"/>
      <Unknown index="12" dependencies="12" dependenciesKind="constant"/>
      <Unknown index="13" dependencies="13" dependenciesKind="constant"/>
      <Unknown index="20" dependencies="9 10 11 12 13" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="21" dependencies="9 10" dependenciesKind="dependent dependent"/>
      <Unknown index="22" dependencies="9 10 11 12 13" dependenciesKind="dependent dependent dependent dependent dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="14" dependencies="11" dependenciesKind="constant"/>
      <Unknown index="15" dependencies="12" dependenciesKind="constant"/>
      <Unknown index="16" dependencies="13" dependenciesKind="constant"/>
      <Unknown index="17" dependencies="7 9 10 12 13" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="18" dependencies="7 9 10 12 13" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="19" dependencies="7 9 10 12 13" dependenciesKind="dependent dependent dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="14" dependencies="11" dependenciesKind="constant"/>
      <Unknown index="15" dependencies="12" dependenciesKind="constant"/>
      <Unknown index="16" dependencies="13" dependenciesKind="constant"/>
      <Unknown index="17" dependencies="1 2 3 4 5 6 7 9 10 12 13" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="18" dependencies="1 2 3 4 5 6 7 9 10 12 13" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="19" dependencies="1 2 3 4 5 6 7 9 10 12 13" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="20" dependencies="1 2 3 4 5 9 10 11 12 13" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="21" dependencies="2 3 4 5 6 9 10" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="22" dependencies="1 2 3 4 5 6 9 10 11 12 13" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
