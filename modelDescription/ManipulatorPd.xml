<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ManipulatorPd" guid="{233c7236-c1ca-4497-2443-02b05c93266c}" description="PD control with gravity compensation for the rotational-prismatic manipulator" generationTool="fmu-core 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="ManipulatorPd" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="ManipulatorPd" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="2" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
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
  <DefaultExperiment startTime="0" stopTime="5" tolerance="0.00000001" stepSize="0.005"/>
  <ModelVariables>
    <ScalarVariable name="m1" valueReference="0" description="Mass of arm 1 (as in the plant)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="m2" valueReference="1" description="Mass of arm 2 (as in the plant)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="l1" valueReference="2" description="Distance from the joint to the centre of mass of arm 1 (as in the plant)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="3" description="Gravitational acceleration (as in the plant)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="kp_q1" valueReference="4" description="Proportional gain of the joint" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" start="10"/>
    </ScalarVariable>
    <ScalarVariable name="kd_q1" valueReference="5" description="Derivative gain of the joint" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="kp_q2" valueReference="6" description="Proportional gain of the slide" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" start="10"/>
    </ScalarVariable>
    <ScalarVariable name="kd_q2" valueReference="7" description="Derivative gain of the slide" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="q1" valueReference="10" description="Angle of arm 1 from the base x axis (from the plant)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="q2" valueReference="11" description="Distance from the joint to the centre of mass of arm 2 (from the plant)" causality="input" variability="continuous">
      <Real unit="m" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="dq1" valueReference="12" description="Angular velocity of arm 1 (from the plant)" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dq2" valueReference="13" description="Sliding velocity of arm 2 (from the plant)" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="q1_ref" valueReference="14" description="Setpoint of the joint angle" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="q2_ref" valueReference="15" description="Setpoint of the slide position" causality="input" variability="continuous">
      <Real unit="m" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="tau1" valueReference="20" description="Joint torque: kp_q1 (q1_ref - q1) - kd_q1 dq1 + (m1 l1 + m2 q2) g cos q1" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="tau2" valueReference="21" description="Slide force: kp_q2 (q2_ref - q2) - kd_q2 dq2 + m2 g sin q1" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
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
      <Unknown index="15" dependencies="9 10 11 13" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="16" dependencies="9 10 12 14" dependenciesKind="dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="15" dependencies="1 2 3 4 5 6 9 10 11 13" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="16" dependencies="2 4 7 8 9 10 12 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
