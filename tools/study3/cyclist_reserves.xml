<?xml version="1.0" encoding="UTF-8" ?>
<!-- Study 3 (tools/study3): reserves for the cyclist model's fourth rib
     joints, which no muscle of the model can hold in a static posture
     (msk-so finds them unbalanced by 0.02 N m without these). -->
<OpenSimDocument Version="40000">
	<ForceSet name="study3_cyclist_reserves">
		<objects>
			<CoordinateActuator name="reserve_T4_r4R_X">
				<coordinate>T4_r4R_X</coordinate>
				<optimal_force>1</optimal_force>
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
			</CoordinateActuator>
			<CoordinateActuator name="reserve_T4_r4L_X">
				<coordinate>T4_r4L_X</coordinate>
				<optimal_force>1</optimal_force>
				<min_control>-Inf</min_control>
				<max_control>Inf</max_control>
			</CoordinateActuator>
		</objects>
		<groups />
	</ForceSet>
</OpenSimDocument>
