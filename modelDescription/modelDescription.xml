<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="sstruct" guid="{283aca32-a882-57bb-5d15-c18fcc99b507}" description="Preloaded 6-link compliant S-structure for cobots (paper Section 3.1, Eq. 1-15): 6 rigid links in series, 5 preloaded joints (joint 1 at the grounded left end), small-angle planar bending dynamics integrated with fixed-step RK4. Inputs: tip force T_r (positive pushes the tip down) and tip torque M_r (positive turns the last link clockwise); the robot&apos;s motion y_base, theta_base moving the clamp. Optional: a human body region hitting the tip (ISO/TS 15066 Annex A, parameter contact), joint end stops (alpha_stop). y up, angles counter-clockwise positive, SI units." author="sstruct developers" version="0.1.0" copyright="Copyright (c) the sstruct developers" license="MIT" generationTool="sstruct-fmu 0.1.0 (quick-xml)" variableNamingConvention="structured" numberOfEventIndicators="10">
  <ModelExchange modelIdentifier="sstruct" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="sstruct" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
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
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="1/rad">
      <BaseUnit rad="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Time">
      <Real quantity="Time" unit="s"/>
    </SimpleType>
    <SimpleType name="Length">
      <Real quantity="Length" unit="m" displayUnit="mm"/>
    </SimpleType>
    <SimpleType name="Velocity">
      <Real quantity="Velocity" unit="m/s"/>
    </SimpleType>
    <SimpleType name="Acceleration">
      <Real quantity="Acceleration" unit="m/s2"/>
    </SimpleType>
    <SimpleType name="Mass">
      <Real quantity="Mass" unit="kg"/>
    </SimpleType>
    <SimpleType name="Inertia">
      <Real quantity="MomentOfInertia" unit="kg.m2"/>
    </SimpleType>
    <SimpleType name="Force">
      <Real quantity="Force" unit="N"/>
    </SimpleType>
    <SimpleType name="Torque">
      <Real quantity="Torque" unit="N.m"/>
    </SimpleType>
    <SimpleType name="Angle">
      <Real quantity="Angle" unit="rad" displayUnit="deg"/>
    </SimpleType>
    <SimpleType name="AngularVelocity">
      <Real quantity="AngularVelocity" unit="rad/s" displayUnit="deg/s"/>
    </SimpleType>
    <SimpleType name="InverseAngle">
      <Real quantity="InverseAngle" unit="1/rad"/>
    </SimpleType>
    <SimpleType name="TranslationalStiffness">
      <Real quantity="TranslationalSpringConstant" unit="N/m"/>
    </SimpleType>
    <SimpleType name="RotationalStiffness">
      <Real quantity="RotationalSpringConstant" unit="N.m/rad"/>
    </SimpleType>
    <SimpleType name="TranslationalDamping">
      <Real quantity="TranslationalDampingConstant" unit="N.s/m"/>
    </SimpleType>
    <SimpleType name="RotationalDamping">
      <Real quantity="RotationalDampingConstant" unit="N.m.s/rad"/>
    </SimpleType>
    <SimpleType name="Energy">
      <Real quantity="Energy" unit="J"/>
    </SimpleType>
    <SimpleType name="Power">
      <Real quantity="Power" unit="W"/>
    </SimpleType>
    <SimpleType name="Ratio">
      <Real quantity="Ratio" unit="1"/>
    </SimpleType>
    <SimpleType name="Kinematics">
      <Enumeration>
        <Item name="small_angle" value="1" description="The paper&apos;s small-angle model (Eq. 6, 12): node heights, a constant mass matrix"/>
        <Item name="exact" value="2" description="A geometrically exact planar chain of rigid links, O(N) articulated-body dynamics"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Calls that return fmi2Error or fmi2Fatal, with the reason"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning or fmi2Discard, with the reason"/>
    <Category name="logCalls" description="Every fmi2 function call with its arguments"/>
    <Category name="logAll" description="All of the above"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real declaredType="Time" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="N" valueReference="1" description="Number of links N of the beam (N - 1 preloaded joints); fixed when the FMU is packaged" causality="output" variability="constant" initial="exact">
      <Integer start="6"/>
    </ScalarVariable>
    <ScalarVariable name="l" valueReference="2" description="Length l of every link (Table 1)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" unit="m" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="3" description="Mass m of every link (Table 1)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Mass" unit="kg" start="0.098"/>
    </ScalarVariable>
    <ScalarVariable name="J" valueReference="4" description="Rotational inertia J of every link about its barycenter (Table 1)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Inertia" unit="kg.m2" start="8.167e-5"/>
    </ScalarVariable>
    <ScalarVariable name="c0" valueReference="5" description="Viscous damping c0 of every joint, torque -c0*der(alpha) (Table 1)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="RotationalDamping" unit="N.m.s/rad" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="6" description="Gravity g acting in -y on every barycenter (bending plane vertical); 0 switches it off" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Acceleration" unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="k_gnd_l" valueReference="7" description="Ground spring on the left-end height y_l (Eq. 15)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="TranslationalStiffness" unit="N/m" start="1000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_gnd_r" valueReference="8" description="Ground spring on the first link&apos;s angle theta[1] (Eq. 15)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="RotationalStiffness" unit="N.m/rad" start="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k[1]" valueReference="9" description="Linear stiffness k of joint 1 past its preload (Eq. 1; joint 1 at the clamp)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="RotationalStiffness" unit="N.m/rad" start="9.1875"/>
    </ScalarVariable>
    <ScalarVariable name="k[2]" valueReference="10" description="Linear stiffness k of joint 2 past its preload (Eq. 1; joint 1 at the clamp)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="RotationalStiffness" unit="N.m/rad" start="9.1875"/>
    </ScalarVariable>
    <ScalarVariable name="k[3]" valueReference="11" description="Linear stiffness k of joint 3 past its preload (Eq. 1; joint 1 at the clamp)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="RotationalStiffness" unit="N.m/rad" start="9.1875"/>
    </ScalarVariable>
    <ScalarVariable name="k[4]" valueReference="12" description="Linear stiffness k of joint 4 past its preload (Eq. 1; joint 1 at the clamp)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="RotationalStiffness" unit="N.m/rad" start="9.1875"/>
    </ScalarVariable>
    <ScalarVariable name="k[5]" valueReference="13" description="Linear stiffness k of joint 5 past its preload (Eq. 1; joint 1 at the clamp)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="RotationalStiffness" unit="N.m/rad" start="9.1875"/>
    </ScalarVariable>
    <ScalarVariable name="M0[1]" valueReference="14" description="Preload torque M0 of joint 1: M = (2 M0/pi) atan(f alpha) + k alpha (Eq. 1 corrected; joint 1 at the clamp, Table 1 numbers joints from the tip)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Torque" unit="N.m" start="2.72"/>
    </ScalarVariable>
    <ScalarVariable name="M0[2]" valueReference="15" description="Preload torque M0 of joint 2: M = (2 M0/pi) atan(f alpha) + k alpha (Eq. 1 corrected; joint 1 at the clamp, Table 1 numbers joints from the tip)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Torque" unit="N.m" start="1.91"/>
    </ScalarVariable>
    <ScalarVariable name="M0[3]" valueReference="16" description="Preload torque M0 of joint 3: M = (2 M0/pi) atan(f alpha) + k alpha (Eq. 1 corrected; joint 1 at the clamp, Table 1 numbers joints from the tip)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Torque" unit="N.m" start="1.32"/>
    </ScalarVariable>
    <ScalarVariable name="M0[4]" valueReference="17" description="Preload torque M0 of joint 4: M = (2 M0/pi) atan(f alpha) + k alpha (Eq. 1 corrected; joint 1 at the clamp, Table 1 numbers joints from the tip)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Torque" unit="N.m" start="0.8"/>
    </ScalarVariable>
    <ScalarVariable name="M0[5]" valueReference="18" description="Preload torque M0 of joint 5: M = (2 M0/pi) atan(f alpha) + k alpha (Eq. 1 corrected; joint 1 at the clamp, Table 1 numbers joints from the tip)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Torque" unit="N.m" start="0.39"/>
    </ScalarVariable>
    <ScalarVariable name="f[1]" valueReference="19" description="Approximation factor f of joint 1&apos;s atan law (Eq. 1), f = tan(pi (1 - eps_rel)/2)/alpha_ref; default eps_rel = 1 % at alpha_ref = 0.01 rad" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="InverseAngle" unit="1/rad" start="6365.674116287169"/>
    </ScalarVariable>
    <ScalarVariable name="f[2]" valueReference="20" description="Approximation factor f of joint 2&apos;s atan law (Eq. 1), f = tan(pi (1 - eps_rel)/2)/alpha_ref; default eps_rel = 1 % at alpha_ref = 0.01 rad" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="InverseAngle" unit="1/rad" start="6365.674116287169"/>
    </ScalarVariable>
    <ScalarVariable name="f[3]" valueReference="21" description="Approximation factor f of joint 3&apos;s atan law (Eq. 1), f = tan(pi (1 - eps_rel)/2)/alpha_ref; default eps_rel = 1 % at alpha_ref = 0.01 rad" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="InverseAngle" unit="1/rad" start="6365.674116287169"/>
    </ScalarVariable>
    <ScalarVariable name="f[4]" valueReference="22" description="Approximation factor f of joint 4&apos;s atan law (Eq. 1), f = tan(pi (1 - eps_rel)/2)/alpha_ref; default eps_rel = 1 % at alpha_ref = 0.01 rad" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="InverseAngle" unit="1/rad" start="6365.674116287169"/>
    </ScalarVariable>
    <ScalarVariable name="f[5]" valueReference="23" description="Approximation factor f of joint 5&apos;s atan law (Eq. 1), f = tan(pi (1 - eps_rel)/2)/alpha_ref; default eps_rel = 1 % at alpha_ref = 0.01 rad" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="InverseAngle" unit="1/rad" start="6365.674116287169"/>
    </ScalarVariable>
    <ScalarVariable name="h_int" valueReference="24" description="Largest RK4 substep; a communication step is split into ceil(H/h_int) equal substeps. Refused above the stability limit h_stable" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Time" unit="s" start="1e-5"/>
    </ScalarVariable>
    <ScalarVariable name="init_static" valueReference="25" description="Start at the static equilibrium under gravity and the start values of T_r, M_r (true), or at the start coordinates *_start at rest (false)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="impactor" valueReference="26" description="Switch on the built-in impactor: drop mass m_d released from rest at t = 0 on a pull-only cable (k_d, c_d) hanging from the tip; its force F_d adds to T_r" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="m_d" valueReference="27" description="Impactor drop mass m_d (Table 1)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Mass" unit="kg" start="0.22"/>
    </ScalarVariable>
    <ScalarVariable name="k_d" valueReference="28" description="Impactor cable stiffness k_d (Table 1)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="TranslationalStiffness" unit="N/m" start="400.0"/>
    </ScalarVariable>
    <ScalarVariable name="c_d" valueReference="29" description="Impactor cable damping c_d (Table 1); F_d = max(0, k_d e + c_d der(e)) while the elongation e &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="TranslationalDamping" unit="N.s/m" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="drop_height" valueReference="30" description="Slack of the impactor cable at release: the mass falls this far before the cable goes taut (default g 0.225^2/2: taut at t = 0.225 s)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" unit="m" start="0.248315625"/>
    </ScalarVariable>
    <ScalarVariable name="L_d" valueReference="31" description="Rest length of the impactor cable; places the drop mass (y_m), does not change the dynamics" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" unit="m" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="y_l_start" valueReference="32" description="Start height of the left end y_l, used when init_static = false" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_1_start" valueReference="33" description="Start angle of link 1 (counter-clockwise positive), used when init_static = false" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_start[1]" valueReference="34" description="Start angle of joint 1 (counter-clockwise positive), used when init_static = false" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_start[2]" valueReference="35" description="Start angle of joint 2 (counter-clockwise positive), used when init_static = false" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_start[3]" valueReference="36" description="Start angle of joint 3 (counter-clockwise positive), used when init_static = false" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_start[4]" valueReference="37" description="Start angle of joint 4 (counter-clockwise positive), used when init_static = false" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_start[5]" valueReference="38" description="Start angle of joint 5 (counter-clockwise positive), used when init_static = false" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="h_stable" valueReference="39" description="RK4 stability limit of the stiffest mode (joints at alpha = 0, stiffness 2 M0 f/pi + k); h_int must not exceed it" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Time" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="T_yield_down[1]" valueReference="40" description="Downward tip load T_r &gt; 0 at which joint 1 reaches its preload, |bending moment| = M0 (gravity included, M_r = 0)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="T_yield_down[2]" valueReference="41" description="Downward tip load T_r &gt; 0 at which joint 2 reaches its preload, |bending moment| = M0 (gravity included, M_r = 0)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="T_yield_down[3]" valueReference="42" description="Downward tip load T_r &gt; 0 at which joint 3 reaches its preload, |bending moment| = M0 (gravity included, M_r = 0)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="T_yield_down[4]" valueReference="43" description="Downward tip load T_r &gt; 0 at which joint 4 reaches its preload, |bending moment| = M0 (gravity included, M_r = 0)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="T_yield_down[5]" valueReference="44" description="Downward tip load T_r &gt; 0 at which joint 5 reaches its preload, |bending moment| = M0 (gravity included, M_r = 0)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="T_yield_up[1]" valueReference="45" description="Upward tip load (T_r &lt; 0) at which joint 1 reaches its preload (gravity included, M_r = 0)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="T_yield_up[2]" valueReference="46" description="Upward tip load (T_r &lt; 0) at which joint 2 reaches its preload (gravity included, M_r = 0)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="T_yield_up[3]" valueReference="47" description="Upward tip load (T_r &lt; 0) at which joint 3 reaches its preload (gravity included, M_r = 0)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="T_yield_up[4]" valueReference="48" description="Upward tip load (T_r &lt; 0) at which joint 4 reaches its preload (gravity included, M_r = 0)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="T_yield_up[5]" valueReference="49" description="Upward tip load (T_r &lt; 0) at which joint 5 reaches its preload (gravity included, M_r = 0)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="T_r" valueReference="50" description="External force at the tip; positive pushes the tip DOWN (-y), potential +T_r*y_tip (paper Eq. 4); held over each step" causality="input" variability="continuous">
      <Real declaredType="Force" unit="N" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="M_r" valueReference="51" description="External torque at the tip; positive turns the last link CLOCKWISE, potential +M_r*theta_tip (paper Eq. 4); held over each step" causality="input" variability="continuous">
      <Real declaredType="Torque" unit="N.m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y_l" valueReference="52" description="Height of the left (grounded) end, +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="theta[1]" valueReference="53" description="Absolute angle of link 1, counter-clockwise positive (Eq. 9)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta[2]" valueReference="54" description="Absolute angle of link 2, counter-clockwise positive (Eq. 9)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta[3]" valueReference="55" description="Absolute angle of link 3, counter-clockwise positive (Eq. 9)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta[4]" valueReference="56" description="Absolute angle of link 4, counter-clockwise positive (Eq. 9)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta[5]" valueReference="57" description="Absolute angle of link 5, counter-clockwise positive (Eq. 9)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta[6]" valueReference="58" description="Absolute angle of link 6, counter-clockwise positive (Eq. 9)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="alpha[1]" valueReference="59" description="Angle of joint 1, theta[i+1] - theta[i], counter-clockwise positive" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="alpha[2]" valueReference="60" description="Angle of joint 2, theta[i+1] - theta[i], counter-clockwise positive" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="alpha[3]" valueReference="61" description="Angle of joint 3, theta[i+1] - theta[i], counter-clockwise positive" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="alpha[4]" valueReference="62" description="Angle of joint 4, theta[i+1] - theta[i], counter-clockwise positive" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="alpha[5]" valueReference="63" description="Angle of joint 5, theta[i+1] - theta[i], counter-clockwise positive" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="y[1]" valueReference="64" description="Height of the barycenter of link 1 (small-angle kinematics, Eq. 6), +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y[2]" valueReference="65" description="Height of the barycenter of link 2 (small-angle kinematics, Eq. 6), +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y[3]" valueReference="66" description="Height of the barycenter of link 3 (small-angle kinematics, Eq. 6), +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y[4]" valueReference="67" description="Height of the barycenter of link 4 (small-angle kinematics, Eq. 6), +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y[5]" valueReference="68" description="Height of the barycenter of link 5 (small-angle kinematics, Eq. 6), +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y[6]" valueReference="69" description="Height of the barycenter of link 6 (small-angle kinematics, Eq. 6), +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y_exact[1]" valueReference="70" description="Height of the barycenter of link 1 with exact trigonometry (Section 3.2), +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y_exact[2]" valueReference="71" description="Height of the barycenter of link 2 with exact trigonometry (Section 3.2), +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y_exact[3]" valueReference="72" description="Height of the barycenter of link 3 with exact trigonometry (Section 3.2), +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y_exact[4]" valueReference="73" description="Height of the barycenter of link 4 with exact trigonometry (Section 3.2), +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y_exact[5]" valueReference="74" description="Height of the barycenter of link 5 with exact trigonometry (Section 3.2), +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y_exact[6]" valueReference="75" description="Height of the barycenter of link 6 with exact trigonometry (Section 3.2), +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="M[1]" valueReference="76" description="Elastic torque of joint 1, M(alpha) of Eq. 1 (damping excluded), same sign as alpha" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Torque" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="M[2]" valueReference="77" description="Elastic torque of joint 2, M(alpha) of Eq. 1 (damping excluded), same sign as alpha" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Torque" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="M[3]" valueReference="78" description="Elastic torque of joint 3, M(alpha) of Eq. 1 (damping excluded), same sign as alpha" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Torque" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="M[4]" valueReference="79" description="Elastic torque of joint 4, M(alpha) of Eq. 1 (damping excluded), same sign as alpha" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Torque" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="M[5]" valueReference="80" description="Elastic torque of joint 5, M(alpha) of Eq. 1 (damping excluded), same sign as alpha" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Torque" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="y_tip" valueReference="81" description="Height of the free tip P_N+1, +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v_tip" valueReference="82" description="Vertical velocity of the tip, +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="a_tip" valueReference="83" description="Vertical acceleration of the tip under the current inputs, +y up (direct feedthrough of T_r, M_r, y_base, theta_base)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="theta_tip" valueReference="84" description="Angle of the last link at the tip, counter-clockwise positive" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="omega_tip" valueReference="85" description="Angular velocity of the last link, counter-clockwise positive" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="AngularVelocity" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="F_d" valueReference="86" description="Impactor cable force (&gt;= 0), pulling the tip down; 0 while slack or without the impactor" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="e_d" valueReference="87" description="Impactor cable elongation y_tip - y_m - L_d; the cable is slack while e_d &lt;= 0" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y_m" valueReference="88" description="Height of the impactor&apos;s drop mass, +y up (constant without the impactor)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v_m" valueReference="89" description="Vertical velocity of the drop mass, +y up" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="eps_n" valueReference="90" description="Small-angle error of the last barycenter&apos;s height, eps_n (Section 3.2)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="eps_rel" valueReference="91" description="Relative small-angle error eps_n,rel of the last barycenter (Section 3.2; the paper reports about 1.5 % at most)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Ratio" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="E_kin" valueReference="92" description="Kinetic energy of the links (and of the drop mass with the impactor, of the body region with contact)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_pot" valueReference="93" description="Potential energy: joints + ground springs + gravity + impactor + contact spring (E_joint + E_ground + E_grav + E_imp + the spring part of E_contact)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_diss" valueReference="94" description="Energy dissipated so far by the joint and cable damping" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="W_ext" valueReference="95" description="Work done on the beam so far by the inputs T_r and M_r" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_joint" valueReference="96" description="Elastic energy stored in the preloaded joints and their end stops" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_ground" valueReference="97" description="Elastic energy stored in the two ground springs, stretched from the base&apos;s anchor (y_base, theta_base)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_grav" valueReference="98" description="Gravitational energy of the links, m g sum(y), zero at y = 0" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_imp" valueReference="99" description="Impactor energy: cable elastic energy plus the drop mass&apos;s gravitational energy" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_balance" valueReference="100" description="Energy balance E_kin + E_pot + E_diss - W_ext (with the robot also + the energy its brakes took - W_drive): constant in time up to integration error while the inputs are held; a jump of y_base or theta_base changes it by the work the robot does moving the anchor" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="y_base" valueReference="101" description="Height of the robot carrying the clamp, +y up: the ground spring k_gnd_l acts on y_l - y_base; held over each step" causality="input" variability="continuous">
      <Real declaredType="Length" unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_base" valueReference="102" description="Angle of the robot carrying the clamp, counter-clockwise positive: the ground spring k_gnd_r acts on theta[1] - theta_base; held over each step" causality="input" variability="continuous">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="contact" valueReference="103" description="Switch on the human body region at the tip (ISO/TS 15066 Annex A two-body model): a mass m_H starting d_H above the tip at speed v_H downward, on a compression-only spring K_H; its force F_c pushes the tip down (adds to T_r). No gravity on the body" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="m_H" valueReference="104" description="Effective mass m_H of the body region (ISO/TS 15066 Table A.3; default: hands and fingers, 0.6 kg)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Mass" unit="kg" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="K_H" valueReference="105" description="Contact stiffness K_H of the body region (ISO/TS 15066 Table A.3; default: hands and fingers, 75 N/mm)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="TranslationalStiffness" unit="N/m" start="75000.0"/>
    </ScalarVariable>
    <ScalarVariable name="v_H" valueReference="106" description="Approach speed v_H &gt; 0 of the body region toward the tip (it starts moving in -y at v_H)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Velocity" unit="m/s" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="d_H" valueReference="107" description="Initial gap d_H &gt;= 0 between the tip and the body region: y_H(0) = y_tip(0) + d_H" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" unit="m" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_stop[1]" valueReference="108" description="End stop of joint 1: beyond |alpha| &gt; alpha_stop a one-sided spring k_stop adds k_stop (|alpha| - alpha_stop) sign(alpha) to M; 0 (the default) = no stop" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_stop[2]" valueReference="109" description="End stop of joint 2: beyond |alpha| &gt; alpha_stop a one-sided spring k_stop adds k_stop (|alpha| - alpha_stop) sign(alpha) to M; 0 (the default) = no stop" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_stop[3]" valueReference="110" description="End stop of joint 3: beyond |alpha| &gt; alpha_stop a one-sided spring k_stop adds k_stop (|alpha| - alpha_stop) sign(alpha) to M; 0 (the default) = no stop" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_stop[4]" valueReference="111" description="End stop of joint 4: beyond |alpha| &gt; alpha_stop a one-sided spring k_stop adds k_stop (|alpha| - alpha_stop) sign(alpha) to M; 0 (the default) = no stop" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_stop[5]" valueReference="112" description="End stop of joint 5: beyond |alpha| &gt; alpha_stop a one-sided spring k_stop adds k_stop (|alpha| - alpha_stop) sign(alpha) to M; 0 (the default) = no stop" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_stop" valueReference="113" description="Stiffness k_stop of every joint end stop (acts only on joints with alpha_stop &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="RotationalStiffness" unit="N.m/rad" start="2800.0"/>
    </ScalarVariable>
    <ScalarVariable name="F_base" valueReference="114" description="Force the link puts on the robot through the clamp, positive pushes the robot DOWN (like T_r): -k_gnd_l (y_l - y_base); at rest N m g + T_r" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="M_base" valueReference="115" description="Torque the link puts on the robot through the clamp, positive CLOCKWISE (like M_r): -k_gnd_r (theta[1] - theta_base); at rest the bending moment at the clamp, T_r N l + m g l N^2/2 + M_r" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Torque" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="F_c" valueReference="116" description="Contact force of the body region (&gt;= 0), K_H max(y_tip - y_H, 0), pushing the tip down; 0 without contact" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="y_H" valueReference="117" description="Height of the body region, +y up; in contact while y_H &lt; y_tip" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v_H_now" valueReference="118" description="Velocity of the body region, +y up (starts at -v_H; 0 without contact)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="E_contact" valueReference="119" description="Contact energy: spring energy K_H max(y_tip - y_H, 0)^2/2 (in E_pot) plus the body&apos;s kinetic energy m_H v_H_now^2/2 (in E_kin)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="F_c_max" valueReference="120" description="Running maximum of F_c since the start, over every RK4 substep" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="theta_max" valueReference="121" description="Running maximum of |theta[k]| over the links since the start, over every RK4 substep. Compare with theta_valid" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_max" valueReference="122" description="Running maximum of |alpha[i]| over the joints since the start, over every RK4 substep" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta_valid" valueReference="123" description="Validity bound of the small-angle model: a result whose theta_max exceeds it is outside the model (at 0.4 rad the small-angle height error of a link is 2.7 %)" causality="output" variability="constant" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="locate_events" valueReference="124" description="Locate the switches of the piecewise laws (the impactor cable: slack/taut at e_d = 0, force clipped at k_d e_d + c_d der(e_d) = 0; the body region&apos;s contact at y_tip = y_H; the end stops at |alpha| = alpha_stop) inside the RK4 substeps to near machine precision and integrate each smooth piece on its own: fourth order through the switches instead of first (true), or the paper&apos;s plain RK4 across them (false)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="p[0]" valueReference="125" description="Height of node 0 (node 0 the clamped end y_l, node N the tip y_tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="p[1]" valueReference="126" description="Height of node 1 (node 0 the clamped end y_l, node N the tip y_tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="p[2]" valueReference="127" description="Height of node 2 (node 0 the clamped end y_l, node N the tip y_tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="p[3]" valueReference="128" description="Height of node 3 (node 0 the clamped end y_l, node N the tip y_tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="p[4]" valueReference="129" description="Height of node 4 (node 0 the clamped end y_l, node N the tip y_tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="p[5]" valueReference="130" description="Height of node 5 (node 0 the clamped end y_l, node N the tip y_tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="p[6]" valueReference="131" description="Height of node 6 (node 0 the clamped end y_l, node N the tip y_tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v[0]" valueReference="132" description="Vertical velocity of node 0 (node 0 the clamped end, node N the tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v[1]" valueReference="133" description="Vertical velocity of node 1 (node 0 the clamped end, node N the tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v[2]" valueReference="134" description="Vertical velocity of node 2 (node 0 the clamped end, node N the tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v[3]" valueReference="135" description="Vertical velocity of node 3 (node 0 the clamped end, node N the tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v[4]" valueReference="136" description="Vertical velocity of node 4 (node 0 the clamped end, node N the tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v[5]" valueReference="137" description="Vertical velocity of node 5 (node 0 the clamped end, node N the tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v[6]" valueReference="138" description="Vertical velocity of node 6 (node 0 the clamped end, node N the tip), +y up; a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="der(p[0])" valueReference="139" description="Derivative of the height of node 0, der(p[0]) = v[0]" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s" derivative="126"/>
    </ScalarVariable>
    <ScalarVariable name="der(p[1])" valueReference="140" description="Derivative of the height of node 1, der(p[1]) = v[1]" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s" derivative="127"/>
    </ScalarVariable>
    <ScalarVariable name="der(p[2])" valueReference="141" description="Derivative of the height of node 2, der(p[2]) = v[2]" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s" derivative="128"/>
    </ScalarVariable>
    <ScalarVariable name="der(p[3])" valueReference="142" description="Derivative of the height of node 3, der(p[3]) = v[3]" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s" derivative="129"/>
    </ScalarVariable>
    <ScalarVariable name="der(p[4])" valueReference="143" description="Derivative of the height of node 4, der(p[4]) = v[4]" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s" derivative="130"/>
    </ScalarVariable>
    <ScalarVariable name="der(p[5])" valueReference="144" description="Derivative of the height of node 5, der(p[5]) = v[5]" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s" derivative="131"/>
    </ScalarVariable>
    <ScalarVariable name="der(p[6])" valueReference="145" description="Derivative of the height of node 6, der(p[6]) = v[6]" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s" derivative="132"/>
    </ScalarVariable>
    <ScalarVariable name="der(v[0])" valueReference="146" description="Vertical acceleration of node 0 under the current inputs (the inverse mass matrix couples every node)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2" derivative="133"/>
    </ScalarVariable>
    <ScalarVariable name="der(v[1])" valueReference="147" description="Vertical acceleration of node 1 under the current inputs (the inverse mass matrix couples every node)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2" derivative="134"/>
    </ScalarVariable>
    <ScalarVariable name="der(v[2])" valueReference="148" description="Vertical acceleration of node 2 under the current inputs (the inverse mass matrix couples every node)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2" derivative="135"/>
    </ScalarVariable>
    <ScalarVariable name="der(v[3])" valueReference="149" description="Vertical acceleration of node 3 under the current inputs (the inverse mass matrix couples every node)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2" derivative="136"/>
    </ScalarVariable>
    <ScalarVariable name="der(v[4])" valueReference="150" description="Vertical acceleration of node 4 under the current inputs (the inverse mass matrix couples every node)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2" derivative="137"/>
    </ScalarVariable>
    <ScalarVariable name="der(v[5])" valueReference="151" description="Vertical acceleration of node 5 under the current inputs (the inverse mass matrix couples every node)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2" derivative="138"/>
    </ScalarVariable>
    <ScalarVariable name="der(v[6])" valueReference="152" description="Vertical acceleration of node 6 under the current inputs (the inverse mass matrix couples every node)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2" derivative="139"/>
    </ScalarVariable>
    <ScalarVariable name="der(y_m)" valueReference="153" description="Derivative of the drop mass&apos;s height, v_m" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s" derivative="89"/>
    </ScalarVariable>
    <ScalarVariable name="der(v_m)" valueReference="154" description="Acceleration of the drop mass (gravity and the cable force; 0 without the impactor)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2" derivative="90"/>
    </ScalarVariable>
    <ScalarVariable name="der(E_diss)" valueReference="155" description="Power dissipated by the joint and cable damping" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Power" unit="W" derivative="95"/>
    </ScalarVariable>
    <ScalarVariable name="der(W_ext)" valueReference="156" description="Power of the inputs T_r and M_r on the beam" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Power" unit="W" derivative="96"/>
    </ScalarVariable>
    <ScalarVariable name="der(y_H)" valueReference="157" description="Derivative of the body region&apos;s height, v_H_now" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s" derivative="118"/>
    </ScalarVariable>
    <ScalarVariable name="der(v_H_now)" valueReference="158" description="Acceleration of the body region, -F_c/m_H (0 without contact)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2" derivative="119"/>
    </ScalarVariable>
    <ScalarVariable name="robot" valueReference="159" description="Switch on the robot at the clamp: a mass m_R moving along y that carries the ground springs&apos; anchor (y_R + y_base), driven toward the body at v_R by a velocity servo, with collision detection (F_detect, alpha_detect), a reaction time t_react and a controlled stop at a_brake, after which its brakes hold it" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="m_R" valueReference="160" description="Effective mass m_R &gt; 0 of the robot at the clamp, moving along y (ISO/TS 15066: M/2 + m_L, half the moving arm&apos;s mass plus the payload)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Mass" unit="kg" start="20.0"/>
    </ScalarVariable>
    <ScalarVariable name="v_R" valueReference="161" description="Commanded speed v_R &gt;= 0 of the robot toward the body region (+y); at t = 0 the robot and the link move together at v_R" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Velocity" unit="m/s" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="omega_R" valueReference="162" description="Bandwidth omega_R &gt;= 0 of the robot&apos;s velocity servo: F_drive = F_hold + clip(m_R omega_R (v_cmd - v_R_now), +-F_R_max); 0 = a free mass (no stop possible)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="AngularVelocity" unit="rad/s" start="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="F_R_max" valueReference="163" description="Force limit F_R_max &gt; 0 of the robot&apos;s drive at the clamp" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Force" unit="N" start="500.0"/>
    </ScalarVariable>
    <ScalarVariable name="F_detect" valueReference="164" description="Force detection: a contact is detected when |F_base - F_base(0)| exceeds F_detect (the robot&apos;s joint-torque observer); 0 = off" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Force" unit="N" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha_detect" valueReference="165" description="Yield detection: a contact is detected when any joint turns more than alpha_detect from its angle at t = 0 (a yield switch); 0 = off" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Angle" unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="t_react" valueReference="166" description="Reaction time t_react &gt;= 0 from detection to the start of the stop" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Time" unit="s" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="a_brake" valueReference="167" description="Deceleration a_brake &gt; 0 of the controlled stop (IEC 60204-1 category 1/2): v_cmd ramps from v_R to 0, then the brakes hold the robot" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Acceleration" unit="m/s2" start="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="clamped" valueReference="168" description="The body region backed by a rigid wall (ISO/TS 15066 quasi-static contact): y_H does not move, m_H and v_H do not act" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="y_R" valueReference="169" description="Position of the robot along y (0 at t = 0); the ground springs&apos; anchor is y_R + y_base; a continuous state" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v_R_now" valueReference="170" description="Velocity of the robot along y; a continuous state (frozen at its value at the stop while the brakes hold the robot, whose velocity is then 0)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="W_drive" valueReference="171" description="Work done by the robot&apos;s drive so far (in W_ext&apos;s share of the energy balance); a continuous state" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="v_cmd" valueReference="172" description="The robot&apos;s commanded speed: v_R, ramping down at a_brake from the stop&apos;s start (and on below 0, unused, once stopped); a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="t_since_detect" valueReference="173" description="Time since the contact was detected (0 before); a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Time" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="t_clock" valueReference="174" description="The robot&apos;s clock (the time, with the robot on; 0 without it); a continuous state" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Time" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="F_drive" valueReference="175" description="Drive force of the robot along +y: F_hold + clip(m_R omega_R (v_cmd - v_R_now), +-F_R_max), F_hold = F_base(0); 0 once stopped (the brakes hold the robot)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="detected" valueReference="176" description="Whether the robot has detected the contact" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="t_detect" valueReference="177" description="Time at which the contact was detected (0 until detected)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Time" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="stopped" valueReference="178" description="Whether the robot has stopped and its brakes hold it" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="d_R" valueReference="179" description="Travel of the robot since t = 0, y_R(t) - y_R(0)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="F_c_end" valueReference="180" description="Contact force F_c while the brakes hold the robot (0 before): at the end of a run long enough for the link to settle, the residual clamping force" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Force" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="der(y_R)" valueReference="181" description="Derivative of the robot&apos;s position, v_R_now (0 once stopped)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Velocity" unit="m/s" derivative="170"/>
    </ScalarVariable>
    <ScalarVariable name="der(v_R_now)" valueReference="182" description="Acceleration of the robot, (F_drive - F_base)/m_R (0 once stopped)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2" derivative="171"/>
    </ScalarVariable>
    <ScalarVariable name="der(W_drive)" valueReference="183" description="Power of the robot&apos;s drive, F_drive v_R_now (0 once stopped)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Power" unit="W" derivative="172"/>
    </ScalarVariable>
    <ScalarVariable name="der(v_cmd)" valueReference="184" description="Rate of the commanded speed: -a_brake from the stop&apos;s start, else 0" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Acceleration" unit="m/s2" derivative="173"/>
    </ScalarVariable>
    <ScalarVariable name="der(t_since_detect)" valueReference="185" description="Rate of the time since detection: 1 once detected, else 0" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Ratio" unit="1" derivative="174"/>
    </ScalarVariable>
    <ScalarVariable name="der(t_clock)" valueReference="186" description="Rate of the robot&apos;s clock: 1 with the robot on, else 0" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="Ratio" unit="1" derivative="175"/>
    </ScalarVariable>
    <ScalarVariable name="kinematics" valueReference="187" description="Kinematics of the chain: small_angle (1, the paper&apos;s linearised model, Eq. 6 and 12; valid to theta_valid = 0.4 rad) or exact (2, a planar chain of rigid links with exact kinematics, both directions, O(N) articulated-body dynamics; valid while no link folds back, |theta| &lt; pi/2). In exact the continuous states p[0] = y_l (m), p[k] = theta[k] (rad) and v[k] their rates" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Kinematics" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="x[1]" valueReference="188" description="Horizontal position of the barycenter of link 1 from the clamp: exact in kinematics = exact, the straight beam&apos;s (i - 1/2) l in small_angle" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="x[2]" valueReference="189" description="Horizontal position of the barycenter of link 2 from the clamp: exact in kinematics = exact, the straight beam&apos;s (i - 1/2) l in small_angle" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="x[3]" valueReference="190" description="Horizontal position of the barycenter of link 3 from the clamp: exact in kinematics = exact, the straight beam&apos;s (i - 1/2) l in small_angle" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="x[4]" valueReference="191" description="Horizontal position of the barycenter of link 4 from the clamp: exact in kinematics = exact, the straight beam&apos;s (i - 1/2) l in small_angle" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="x[5]" valueReference="192" description="Horizontal position of the barycenter of link 5 from the clamp: exact in kinematics = exact, the straight beam&apos;s (i - 1/2) l in small_angle" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="x[6]" valueReference="193" description="Horizontal position of the barycenter of link 6 from the clamp: exact in kinematics = exact, the straight beam&apos;s (i - 1/2) l in small_angle" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="x_tip" valueReference="194" description="Horizontal position of the tip from the clamp: exact in kinematics = exact (N l for a straight beam), N l in small_angle" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="theta_limit" valueReference="195" description="Largest |theta| the kinematics in use are trusted to: theta_valid (0.4 rad) in small_angle, pi/2 in exact (a link beyond the vertical folds the structure back and is refused). Compare with theta_max" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Angle" unit="rad"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="53" dependencies="126"/>
      <Unknown index="54" dependencies="126 127"/>
      <Unknown index="55" dependencies="127 128"/>
      <Unknown index="56" dependencies="128 129"/>
      <Unknown index="57" dependencies="129 130"/>
      <Unknown index="58" dependencies="130 131"/>
      <Unknown index="59" dependencies="131 132"/>
      <Unknown index="60" dependencies="126 127 128"/>
      <Unknown index="61" dependencies="127 128 129"/>
      <Unknown index="62" dependencies="128 129 130"/>
      <Unknown index="63" dependencies="129 130 131"/>
      <Unknown index="64" dependencies="130 131 132"/>
      <Unknown index="65" dependencies="126 127"/>
      <Unknown index="66" dependencies="126 127 128"/>
      <Unknown index="67" dependencies="126 127 128 129"/>
      <Unknown index="68" dependencies="126 127 128 129 130"/>
      <Unknown index="69" dependencies="126 127 128 129 130 131"/>
      <Unknown index="70" dependencies="126 127 128 129 130 131 132"/>
      <Unknown index="71" dependencies="126 127"/>
      <Unknown index="72" dependencies="126 127 128"/>
      <Unknown index="73" dependencies="126 127 128 129"/>
      <Unknown index="74" dependencies="126 127 128 129 130"/>
      <Unknown index="75" dependencies="126 127 128 129 130 131"/>
      <Unknown index="76" dependencies="126 127 128 129 130 131 132"/>
      <Unknown index="77" dependencies="126 127 128"/>
      <Unknown index="78" dependencies="127 128 129"/>
      <Unknown index="79" dependencies="128 129 130"/>
      <Unknown index="80" dependencies="129 130 131"/>
      <Unknown index="81" dependencies="130 131 132"/>
      <Unknown index="82" dependencies="126 127 128 129 130 131 132"/>
      <Unknown index="83" dependencies="127 128 129 130 131 132 133 134 135 136 137 138 139"/>
      <Unknown index="84" dependencies="51 52 89 90 102 103 118 126 127 128 129 130 131 132 133 134 135 136 137 138 139 170"/>
      <Unknown index="85" dependencies="131 132"/>
      <Unknown index="86" dependencies="138 139"/>
      <Unknown index="87" dependencies="89 90 126 127 128 129 130 131 132 133 134 135 136 137 138 139"/>
      <Unknown index="88" dependencies="89 126 127 128 129 130 131 132"/>
      <Unknown index="89" dependencies="89"/>
      <Unknown index="90" dependencies="90"/>
      <Unknown index="91" dependencies="126 127 128 129 130 131 132"/>
      <Unknown index="92" dependencies="126 127 128 129 130 131 132"/>
      <Unknown index="93" dependencies="90 119 127 128 129 130 131 132 133 134 135 136 137 138 139 171"/>
      <Unknown index="94" dependencies="89 102 103 118 126 127 128 129 130 131 132 170"/>
      <Unknown index="95" dependencies="95"/>
      <Unknown index="96" dependencies="96"/>
      <Unknown index="97" dependencies="126 127 128 129 130 131 132"/>
      <Unknown index="98" dependencies="102 103 126 127 170"/>
      <Unknown index="99" dependencies="126 127 128 129 130 131 132"/>
      <Unknown index="100" dependencies="89 126 127 128 129 130 131 132"/>
      <Unknown index="101" dependencies="89 90 95 96 102 103 118 119 126 127 128 129 130 131 132 133 134 135 136 137 138 139 170 171 172"/>
      <Unknown index="115" dependencies="102 126 170"/>
      <Unknown index="116" dependencies="103 126 127"/>
      <Unknown index="117" dependencies="118 126 127 128 129 130 131 132"/>
      <Unknown index="118" dependencies="118"/>
      <Unknown index="119" dependencies="119"/>
      <Unknown index="120" dependencies="118 119 126 127 128 129 130 131 132"/>
      <Unknown index="121" dependencies=""/>
      <Unknown index="122" dependencies=""/>
      <Unknown index="123" dependencies=""/>
      <Unknown index="124" dependencies=""/>
      <Unknown index="170" dependencies="170"/>
      <Unknown index="171" dependencies="171"/>
      <Unknown index="172" dependencies="172"/>
      <Unknown index="176" dependencies="171 173"/>
      <Unknown index="177" dependencies=""/>
      <Unknown index="178" dependencies="174 175"/>
      <Unknown index="179" dependencies=""/>
      <Unknown index="180" dependencies="170"/>
      <Unknown index="181" dependencies="118 126 127 128 129 130 131 132"/>
      <Unknown index="189" dependencies="127"/>
      <Unknown index="190" dependencies="127 128"/>
      <Unknown index="191" dependencies="127 128 129"/>
      <Unknown index="192" dependencies="127 128 129 130"/>
      <Unknown index="193" dependencies="127 128 129 130 131"/>
      <Unknown index="194" dependencies="127 128 129 130 131 132"/>
      <Unknown index="195" dependencies="127 128 129 130 131 132"/>
    </Outputs>
    <Derivatives>
      <Unknown index="140" dependencies="133"/>
      <Unknown index="141" dependencies="134"/>
      <Unknown index="142" dependencies="135"/>
      <Unknown index="143" dependencies="136"/>
      <Unknown index="144" dependencies="137"/>
      <Unknown index="145" dependencies="138"/>
      <Unknown index="146" dependencies="139"/>
      <Unknown index="147" dependencies="51 52 89 90 102 103 118 126 127 128 129 130 131 132 133 134 135 136 137 138 139 170"/>
      <Unknown index="148" dependencies="51 52 89 90 102 103 118 126 127 128 129 130 131 132 133 134 135 136 137 138 139 170"/>
      <Unknown index="149" dependencies="51 52 89 90 102 103 118 126 127 128 129 130 131 132 133 134 135 136 137 138 139 170"/>
      <Unknown index="150" dependencies="51 52 89 90 102 103 118 126 127 128 129 130 131 132 133 134 135 136 137 138 139 170"/>
      <Unknown index="151" dependencies="51 52 89 90 102 103 118 126 127 128 129 130 131 132 133 134 135 136 137 138 139 170"/>
      <Unknown index="152" dependencies="51 52 89 90 102 103 118 126 127 128 129 130 131 132 133 134 135 136 137 138 139 170"/>
      <Unknown index="153" dependencies="51 52 89 90 102 103 118 126 127 128 129 130 131 132 133 134 135 136 137 138 139 170"/>
      <Unknown index="154" dependencies="90"/>
      <Unknown index="155" dependencies="89 90 126 127 128 129 130 131 132 133 134 135 136 137 138 139"/>
      <Unknown index="156" dependencies="89 90 126 127 128 129 130 131 132 133 134 135 136 137 138 139"/>
      <Unknown index="157" dependencies="51 52 127 128 129 130 131 132 133 134 135 136 137 138 139"/>
      <Unknown index="158" dependencies="119"/>
      <Unknown index="159" dependencies="118 126 127 128 129 130 131 132"/>
      <Unknown index="182" dependencies="171"/>
      <Unknown index="183" dependencies="102 126 170 171 173"/>
      <Unknown index="184" dependencies="171 173"/>
      <Unknown index="185" dependencies=""/>
      <Unknown index="186" dependencies=""/>
      <Unknown index="187" dependencies=""/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="122"/>
      <Unknown index="123"/>
      <Unknown index="126"/>
      <Unknown index="127"/>
      <Unknown index="128"/>
      <Unknown index="129"/>
      <Unknown index="130"/>
      <Unknown index="131"/>
      <Unknown index="132"/>
      <Unknown index="133"/>
      <Unknown index="134"/>
      <Unknown index="135"/>
      <Unknown index="136"/>
      <Unknown index="137"/>
      <Unknown index="138"/>
      <Unknown index="139"/>
      <Unknown index="140"/>
      <Unknown index="141"/>
      <Unknown index="142"/>
      <Unknown index="143"/>
      <Unknown index="144"/>
      <Unknown index="145"/>
      <Unknown index="146"/>
      <Unknown index="147"/>
      <Unknown index="148"/>
      <Unknown index="149"/>
      <Unknown index="150"/>
      <Unknown index="151"/>
      <Unknown index="152"/>
      <Unknown index="153"/>
      <Unknown index="154"/>
      <Unknown index="155"/>
      <Unknown index="156"/>
      <Unknown index="157"/>
      <Unknown index="158"/>
      <Unknown index="159"/>
      <Unknown index="170"/>
      <Unknown index="171"/>
      <Unknown index="172"/>
      <Unknown index="173"/>
      <Unknown index="174"/>
      <Unknown index="175"/>
      <Unknown index="176"/>
      <Unknown index="177"/>
      <Unknown index="178"/>
      <Unknown index="179"/>
      <Unknown index="180"/>
      <Unknown index="181"/>
      <Unknown index="182"/>
      <Unknown index="183"/>
      <Unknown index="184"/>
      <Unknown index="185"/>
      <Unknown index="186"/>
      <Unknown index="187"/>
      <Unknown index="189"/>
      <Unknown index="190"/>
      <Unknown index="191"/>
      <Unknown index="192"/>
      <Unknown index="193"/>
      <Unknown index="194"/>
      <Unknown index="195"/>
      <Unknown index="196"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
