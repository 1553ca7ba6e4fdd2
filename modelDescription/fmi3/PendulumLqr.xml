<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="PendulumLqr" instantiationToken="{6a2533cf-0276-4a27-065c-b2b77c907fbb}" description="LQR state feedback tau = -K (x - x_ref) with saturation for the double inverted pendulum on a cart" generationTool="fmu-core 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="PendulumLqr" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="PendulumLqr" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="2" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N/rad">
      <BaseUnit kg="1" m="1" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N.s/rad">
      <BaseUnit kg="1" m="1" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="Solver" description="Integration method used inside fmi3DoStep">
      <Item name="dopri5" value="1" description="Dormand-Prince 5(4), adaptive step size with error control (6 evaluations per step)"/>
      <Item name="dop853" value="2" description="Dormand-Prince 8(5,3) after Hairer&apos;s DOP853, adaptive step size with error control (12 evaluations per step), cheapest at tight tolerances and long steps"/>
      <Item name="rk4" value="3" description="Classical Runge-Kutta 4 at a fixed internal step of at most fixed_step, no error control"/>
      <Item name="auto" value="4" description="The default: adaptive step size with error control; a step that must land on the next communication point (inputs were set) takes the embedded pair that needs the fewest evaluations at the step sizes the error control proposes, Ralston 3(2) (2 per step and 1 where the next step starts: no derivative at the end of the step), Bogacki-Shampine 3(2) (3 per step), dopri5 or dop853, and the others dop853"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialization, steps, resets and termination"/>
    <Category name="logStatusWarning" description="Calls that returned fmi3Warning"/>
    <Category name="logStatusDiscard" description="Calls that returned fmi3Discard"/>
    <Category name="logStatusError" description="Calls that returned fmi3Error"/>
    <Category name="logStatusFatal" description="Calls that returned fmi3Fatal"/>
    <Category name="logFmiCall" description="Every call of an FMI function, with its arguments"/>
    <Category name="logAll" description="Everything above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" tolerance="0.00000001" stepSize="0.005"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000000002" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="k_q1" valueReference="0" description="Gain on the cart position error" causality="parameter" variability="fixed" initial="exact" unit="N/m" start="100.00000000011596"/>
    <Float64 name="k_q2" valueReference="1" description="Gain on the angle of the first rod" causality="parameter" variability="fixed" initial="exact" unit="N/rad" start="2316.8727235721963"/>
    <Float64 name="k_q3" valueReference="2" description="Gain on the angle of the second rod" causality="parameter" variability="fixed" initial="exact" unit="N/rad" start="-1751.660686600385"/>
    <Float64 name="k_dq1" valueReference="3" description="Gain on the cart velocity" causality="parameter" variability="fixed" initial="exact" unit="N.s/m" start="109.10170109538228"/>
    <Float64 name="k_dq2" valueReference="4" description="Gain on the angular velocity of the first rod" causality="parameter" variability="fixed" initial="exact" unit="N.s/rad" start="573.4167473173397"/>
    <Float64 name="k_dq3" valueReference="5" description="Gain on the angular velocity of the second rod" causality="parameter" variability="fixed" initial="exact" unit="N.s/rad" start="-353.2543702919452"/>
    <Float64 name="tau_max" valueReference="6" description="Saturation: the largest force magnitude the actuator delivers" causality="parameter" variability="fixed" initial="exact" unit="N" start="100"/>
    <Float64 name="q1" valueReference="10" description="Cart position (from the plant)" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="q2" valueReference="11" description="Angle of the first rod from the upward vertical (from the plant)" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0"/>
    <Float64 name="q3" valueReference="12" description="Angle of the second rod from the upward vertical (from the plant)" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0"/>
    <Float64 name="dq1" valueReference="13" description="Cart velocity (from the plant)" causality="input" variability="continuous" unit="m/s" start="0"/>
    <Float64 name="dq2" valueReference="14" description="Angular velocity of the first rod (from the plant)" causality="input" variability="continuous" unit="rad/s" displayUnit="deg/s" start="0"/>
    <Float64 name="dq3" valueReference="15" description="Angular velocity of the second rod (from the plant)" causality="input" variability="continuous" unit="rad/s" displayUnit="deg/s" start="0"/>
    <Float64 name="q1_ref" valueReference="16" description="Reference cart position" causality="input" variability="continuous" unit="m" start="0"/>
    <Float64 name="tau" valueReference="20" description="Horizontal force on the cart, -K (x - x_ref) limited to [-tau_max, tau_max]" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Enumeration name="solver" valueReference="1000000000" description="Integrator inside fmi3DoStep; the adaptive ones keep the local error below the experiment&apos;s relative tolerance (fmi3EnterInitializationMode, else the DefaultExperiment tolerance) times (nominal + |x|) of each state" causality="parameter" variability="fixed" initial="exact" declaredType="Solver" start="4"/>
    <Float64 name="fixed_step" valueReference="1000000001" description="Largest internal step of the fixed-step method (rk4), shortened to land exactly on each communication point; must be finite and &gt; 0" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.001"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="20" dependencies="10 11 12 13 14 15 16" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="20" dependencies="0 1 2 3 4 5 6 10 11 12 13 14 15 16" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
