//! The binary encoding of types with a dimension parameter (bincode 2):
//! each field in declaration order, exactly as `#[derive(Encode, Decode)]`
//! writes it (the derive does not take a parameter with a default).

/// `Encode`, `Decode` and `BorrowDecode` for a struct, field by field:
/// `codec!([generics] Name<args> { field: Type, … })`.
#[doc(hidden)]
#[macro_export]
macro_rules! codec {
    ([$($gen:tt)*] $name:ident<$($arg:tt),*> { $($field:ident: $ty:ty),* $(,)? }) => {
        impl<$($gen)*> ::bincode::Encode for $name<$($arg),*> {
            fn encode<E: ::bincode::enc::Encoder>(
                &self,
                encoder: &mut E,
            ) -> Result<(), ::bincode::error::EncodeError> {
                $(::bincode::Encode::encode(&self.$field, encoder)?;)*
                Ok(())
            }
        }
        impl<__C, $($gen)*> ::bincode::Decode<__C> for $name<$($arg),*>
        where
            $($ty: ::bincode::Decode<__C>,)*
        {
            fn decode<X: ::bincode::de::Decoder<Context = __C>>(
                decoder: &mut X,
            ) -> Result<Self, ::bincode::error::DecodeError> {
                Ok($name {
                    $($field: ::bincode::Decode::decode(decoder)?,)*
                })
            }
        }
        impl<'de, __C, $($gen)*> ::bincode::BorrowDecode<'de, __C> for $name<$($arg),*>
        where
            $($ty: ::bincode::Decode<__C>,)*
        {
            fn borrow_decode<X: ::bincode::de::BorrowDecoder<'de, Context = __C>>(
                decoder: &mut X,
            ) -> Result<Self, ::bincode::error::DecodeError> {
                ::bincode::Decode::decode(decoder)
            }
        }
    };
}
