<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<ExternalLoads name="loads">
		<objects>
			<ExternalForce name="RightForce">
				<force_identifier>ground_force_v</force_identifier>
			</ExternalForce>
		</objects>
		<datafile>grf.mot</datafile>
	</ExternalLoads>
</OpenSimDocument>
