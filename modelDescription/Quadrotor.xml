<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Quadrotor" guid="{908a3101-13b6-c798-6e25-8abc5944adb3}" description="Quadrotor rigid body driven by four rotor thrusts and torques; attitude integrated as a unit quaternion" generationTool="fmu-core 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Quadrotor" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="Quadrotor" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="2" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
      <DisplayUnit name="deg/s2" factor="57.29577951308232"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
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
    <ScalarVariable name="m" valueReference="0" description="Mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="L" valueReference="1" description="Arm length: distance from the centre of mass to each rotor axis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.17"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="2" description="Gravitational acceleration (along -z)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="Ixx" valueReference="3" description="Inertia matrix entry J_xx (body axes, about the centre of mass)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.00365"/>
    </ScalarVariable>
    <ScalarVariable name="Iyy" valueReference="4" description="Inertia matrix entry J_yy" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.00368"/>
    </ScalarVariable>
    <ScalarVariable name="Izz" valueReference="5" description="Inertia matrix entry J_zz" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.00703"/>
    </ScalarVariable>
    <ScalarVariable name="Ixy" valueReference="6" description="Inertia matrix entry J_xy = J_yx (minus the product of inertia)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Ixz" valueReference="7" description="Inertia matrix entry J_xz = J_zx" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="Iyz" valueReference="8" description="Inertia matrix entry J_yz = J_zy" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="F1" valueReference="10" description="Rotor thrust along body z" causality="input" variability="continuous">
      <Real unit="N" start="1.22625"/>
    </ScalarVariable>
    <ScalarVariable name="F2" valueReference="11" description="Rotor thrust along body z" causality="input" variability="continuous">
      <Real unit="N" start="1.22625"/>
    </ScalarVariable>
    <ScalarVariable name="F3" valueReference="12" description="Rotor thrust along body z" causality="input" variability="continuous">
      <Real unit="N" start="1.22625"/>
    </ScalarVariable>
    <ScalarVariable name="F4" valueReference="13" description="Rotor thrust along body z" causality="input" variability="continuous">
      <Real unit="N" start="1.22625"/>
    </ScalarVariable>
    <ScalarVariable name="T1" valueReference="14" description="Rotor reaction torque about body z" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="T2" valueReference="15" description="Rotor reaction torque about body z" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="T3" valueReference="16" description="Rotor reaction torque about body z" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="T4" valueReference="17" description="Rotor reaction torque about body z" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="20" description="Position of the centre of mass, inertial x" causality="output" variability="continuous" initial="exact">
      <Real unit="m" start="0" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="21" description="Position of the centre of mass, inertial y" causality="output" variability="continuous" initial="exact">
      <Real unit="m" start="0" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="22" description="Position of the centre of mass, inertial z (up)" causality="output" variability="continuous" initial="exact">
      <Real unit="m" start="0" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="vx" valueReference="23" description="Velocity, inertial x" causality="output" variability="continuous" initial="exact">
      <Real unit="m/s" start="0" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="vy" valueReference="24" description="Velocity, inertial y" causality="output" variability="continuous" initial="exact">
      <Real unit="m/s" start="0" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="vz" valueReference="25" description="Velocity, inertial z" causality="output" variability="continuous" initial="exact">
      <Real unit="m/s" start="0" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="omega_x" valueReference="29" description="Angular velocity, body x" causality="output" variability="continuous" initial="exact">
      <Real unit="rad/s" displayUnit="deg/s" start="0" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="omega_y" valueReference="30" description="Angular velocity, body y" causality="output" variability="continuous" initial="exact">
      <Real unit="rad/s" displayUnit="deg/s" start="0" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="omega_z" valueReference="31" description="Angular velocity, body z" causality="output" variability="continuous" initial="exact">
      <Real unit="rad/s" displayUnit="deg/s" start="0" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="quaternion_w" valueReference="32" description="Attitude quaternion (unit), scalar part" causality="local" variability="continuous" initial="calculated">
      <Real unit="1" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="quaternion_x" valueReference="33" description="Attitude quaternion (unit), x part" causality="local" variability="continuous" initial="calculated">
      <Real unit="1" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="quaternion_y" valueReference="34" description="Attitude quaternion (unit), y part" causality="local" variability="continuous" initial="calculated">
      <Real unit="1" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="quaternion_z" valueReference="35" description="Attitude quaternion (unit), z part" causality="local" variability="continuous" initial="calculated">
      <Real unit="1" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="50" description="Time derivative of x" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="18"/>
    </ScalarVariable>
    <ScalarVariable name="der(y)" valueReference="51" description="Time derivative of y" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="19"/>
    </ScalarVariable>
    <ScalarVariable name="der(z)" valueReference="52" description="Time derivative of z" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="20"/>
    </ScalarVariable>
    <ScalarVariable name="der(vx)" valueReference="53" description="Time derivative of vx" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="21"/>
    </ScalarVariable>
    <ScalarVariable name="der(vy)" valueReference="54" description="Time derivative of vy" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="22"/>
    </ScalarVariable>
    <ScalarVariable name="der(vz)" valueReference="55" description="Time derivative of vz" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="23"/>
    </ScalarVariable>
    <ScalarVariable name="der(omega_x)" valueReference="59" description="Time derivative of omega_x" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2" derivative="24"/>
    </ScalarVariable>
    <ScalarVariable name="der(omega_y)" valueReference="60" description="Time derivative of omega_y" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2" derivative="25"/>
    </ScalarVariable>
    <ScalarVariable name="der(omega_z)" valueReference="61" description="Time derivative of omega_z" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2" derivative="26"/>
    </ScalarVariable>
    <ScalarVariable name="der(quaternion_w)" valueReference="62" description="Time derivative of quaternion_w" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="27"/>
    </ScalarVariable>
    <ScalarVariable name="der(quaternion_x)" valueReference="63" description="Time derivative of quaternion_x" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="28"/>
    </ScalarVariable>
    <ScalarVariable name="der(quaternion_y)" valueReference="64" description="Time derivative of quaternion_y" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="29"/>
    </ScalarVariable>
    <ScalarVariable name="der(quaternion_z)" valueReference="65" description="Time derivative of quaternion_z" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="30"/>
    </ScalarVariable>
    <ScalarVariable name="alpha" valueReference="26" description="Z-X-Y Euler angle about inertial z (yaw); sets the initial attitude" causality="output" variability="continuous" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="beta" valueReference="27" description="Z-X-Y Euler angle about the intermediate x (roll), in [-pi/2, pi/2]; sets the initial attitude" causality="output" variability="continuous" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="gamma" valueReference="28" description="Z-X-Y Euler angle about body y (pitch); sets the initial attitude" causality="output" variability="continuous" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="R11" valueReference="70" description="Entry of the rotation matrix R_b^i (body to inertial axes)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="R12" valueReference="71" description="Entry of the rotation matrix R_b^i (body to inertial axes)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="R13" valueReference="72" description="Entry of the rotation matrix R_b^i (body to inertial axes)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="R21" valueReference="73" description="Entry of the rotation matrix R_b^i (body to inertial axes)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="R22" valueReference="74" description="Entry of the rotation matrix R_b^i (body to inertial axes)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="R23" valueReference="75" description="Entry of the rotation matrix R_b^i (body to inertial axes)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="R31" valueReference="76" description="Entry of the rotation matrix R_b^i (body to inertial axes)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="R32" valueReference="77" description="Entry of the rotation matrix R_b^i (body to inertial axes)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="R33" valueReference="78" description="Entry of the rotation matrix R_b^i (body to inertial axes)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="kinetic_energy" valueReference="80" description="Kinetic energy 1/2 m v.v + 1/2 omega^T J omega" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="potential_energy" valueReference="81" description="Potential energy m g z" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="energy" valueReference="82" description="Total energy" causality="output" variability="continuous" initial="calculated">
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
      <Unknown index="18" dependencies="18" dependenciesKind="constant"/>
      <Unknown index="19" dependencies="19" dependenciesKind="constant"/>
      <Unknown index="20" dependencies="20" dependenciesKind="constant"/>
      <Unknown index="21" dependencies="21" dependenciesKind="constant"/>
      <Unknown index="22" dependencies="22" dependenciesKind="constant"/>
      <Unknown index="23" dependencies="23" dependenciesKind="constant"/>
      <Unknown index="24" dependencies="24" dependenciesKind="constant"/>
      <Unknown index="25" dependencies="25" dependenciesKind="constant"/>
      <Unknown index="26" dependencies="26" dependenciesKind="constant"/>
      <Unknown index="44" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="45" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="46" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="47" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="48" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="49" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="50" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="51" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="52" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="53" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="54" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="55" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="56" dependencies="21 22 23 24 25 26" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="57" dependencies="20" dependenciesKind="dependent"/>
      <Unknown index="58" dependencies="20 21 22 23 24 25 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    </Outputs>
    <Derivatives>
      <Unknown index="31" dependencies="21" dependenciesKind="constant"/>
      <Unknown index="32" dependencies="22" dependenciesKind="constant"/>
      <Unknown index="33" dependencies="23" dependenciesKind="constant"/>
      <Unknown index="34" dependencies="10 11 12 13 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="35" dependencies="10 11 12 13 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="36" dependencies="10 11 12 13 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="37" dependencies="10 11 12 13 14 15 16 17 24 25 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="38" dependencies="10 11 12 13 14 15 16 17 24 25 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="39" dependencies="10 11 12 13 14 15 16 17 24 25 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="40" dependencies="24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="41" dependencies="24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="42" dependencies="24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="43" dependencies="24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="27" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="28" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="29" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="30" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="31" dependencies="21" dependenciesKind="constant"/>
      <Unknown index="32" dependencies="22" dependenciesKind="constant"/>
      <Unknown index="33" dependencies="23" dependenciesKind="constant"/>
      <Unknown index="34" dependencies="1 10 11 12 13 44 45 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="35" dependencies="1 10 11 12 13 44 45 46" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="36" dependencies="1 3 10 11 12 13 44 45 46" dependenciesKind="dependent constant dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="37" dependencies="2 4 5 6 7 8 9 10 11 12 13 14 15 16 17 24 25 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="38" dependencies="2 4 5 6 7 8 9 10 11 12 13 14 15 16 17 24 25 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="39" dependencies="2 4 5 6 7 8 9 10 11 12 13 14 15 16 17 24 25 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="40" dependencies="24 25 26 44 45 46" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="41" dependencies="24 25 26 44 45 46" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="42" dependencies="24 25 26 44 45 46" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="43" dependencies="24 25 26 44 45 46" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="47" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="48" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="49" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="50" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="51" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="52" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="53" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="54" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="55" dependencies="44 45 46" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="56" dependencies="1 4 5 6 7 8 9 21 22 23 24 25 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="57" dependencies="1 3 20" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="58" dependencies="1 3 4 5 6 7 8 9 20 21 22 23 24 25 26" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
