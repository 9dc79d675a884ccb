<?xml version="1.0" encoding="UTF-8" ?>
<!-- Residual actuators on the pelvis free joint for static optimization, as
     OpenSim's gait examples add them: the marker-derived motion and the
     plates are not exactly consistent, so the six pelvis rows need a
     small, costly actuator each. optimal_force 1 (N or N m per unit
     control) makes every newton of residual cost as much as a fully
     activated muscle, so muscles carry all they can. No lumbar or limb
     coordinate gets one here (the model has limb reserves of its own). -->
<OpenSimDocument Version="40000">
	<ForceSet name="pelvis_residuals">
		<objects>
			<CoordinateActuator name="residual_pelvis_tilt">
				<appliesForce>true</appliesForce>
				<coordinate>pelvis_tilt</coordinate>
				<optimal_force>1</optimal_force>
				<min_control>-inf</min_control>
				<max_control>inf</max_control>
			</CoordinateActuator>
			<CoordinateActuator name="residual_pelvis_list">
				<appliesForce>true</appliesForce>
				<coordinate>pelvis_list</coordinate>
				<optimal_force>1</optimal_force>
				<min_control>-inf</min_control>
				<max_control>inf</max_control>
			</CoordinateActuator>
			<CoordinateActuator name="residual_pelvis_rotation">
				<appliesForce>true</appliesForce>
				<coordinate>pelvis_rotation</coordinate>
				<optimal_force>1</optimal_force>
				<min_control>-inf</min_control>
				<max_control>inf</max_control>
			</CoordinateActuator>
			<CoordinateActuator name="residual_pelvis_tx">
				<appliesForce>true</appliesForce>
				<coordinate>pelvis_tx</coordinate>
				<optimal_force>1</optimal_force>
				<min_control>-inf</min_control>
				<max_control>inf</max_control>
			</CoordinateActuator>
			<CoordinateActuator name="residual_pelvis_ty">
				<appliesForce>true</appliesForce>
				<coordinate>pelvis_ty</coordinate>
				<optimal_force>1</optimal_force>
				<min_control>-inf</min_control>
				<max_control>inf</max_control>
			</CoordinateActuator>
			<CoordinateActuator name="residual_pelvis_tz">
				<appliesForce>true</appliesForce>
				<coordinate>pelvis_tz</coordinate>
				<optimal_force>1</optimal_force>
				<min_control>-inf</min_control>
				<max_control>inf</max_control>
			</CoordinateActuator>
		</objects>
		<groups />
	</ForceSet>
</OpenSimDocument>
